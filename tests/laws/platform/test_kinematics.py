"""Stewart kinematics: IK/FK round trip, analytic Jacobian, warm-started Newton."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.laws.platform.stewart import Stewart, rotation


@pytest.fixture(scope="module")
def stewart(plant):
    return Stewart.from_plant(plant)


def _random_poses(stewart, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = stewart.home + np.r_[rng.uniform(-0.12, 0.12), rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.15, 0.15, 3)]
        if stewart.reachable(q):
            out.append(q)
    return out


def test_mid_stroke_height_puts_every_leg_at_mid_stroke(stewart, plant):
    # Table 1: mid-stroke = l0 + 12.5 mm + 196 mm = 1408.5 mm
    l = stewart.inverse([stewart.mid_stroke_height_m, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(l, 1.4085, atol=1e-12)
    assert stewart.length_max_m - stewart.length_min_m == pytest.approx(plant.cylinder.stroke_m)


def test_home_stands_home_offset_from_mid_stroke(stewart, plant):
    """Home is the level, centred pose ``[stewart] home_offset_m`` along x from the mid-stroke
    one; every leg there is sqrt(x^2 + d^2) with d the joints' lateral distance (the same for
    every leg by symmetry: sqrt(l_mid^2 - x_mid^2) = sqrt(1.4085^2 - x_mid^2))."""
    off = plant.stewart.home_offset_m
    assert off == pytest.approx(-0.080)          # the shipped rig: 80 mm back (examples/plant.toml)
    x_mid = stewart.mid_stroke_height_m
    np.testing.assert_allclose(stewart.home, [x_mid + off, 0, 0, 0, 0, 0], atol=1e-15)
    d2 = 1.4085**2 - x_mid**2
    np.testing.assert_allclose(stewart.inverse(stewart.home), np.sqrt((x_mid + off) ** 2 + d2), atol=1e-12)
    # the legs lean: 80 mm of x shortens each leg by less (the cosine of its lean, ~0.93)
    assert 0.070 < 1.4085 - stewart.inverse(stewart.home)[0] < 0.080


def test_home_offset_outside_the_stroke_is_refused(plant):
    from dataclasses import replace

    from umbilical_design.core.errors import ParameterError

    st = Stewart.from_plant(plant)
    lo, hi = st.length_min_m, st.length_max_m
    d2 = 1.4085**2 - st.mid_stroke_height_m**2
    # the offsets that put every leg exactly at a stroke end, by the closed form
    back, fwd = np.sqrt(lo**2 - d2) - st.mid_stroke_height_m, np.sqrt(hi**2 - d2) - st.mid_stroke_height_m
    for off in (back + 1e-4, fwd - 1e-4):
        g = replace(plant.stewart, home_offset_m=float(off))
        assert Stewart.from_plant(replace(plant, stewart=g)).home[0] == pytest.approx(st.mid_stroke_height_m + off)
    for off in (back - 1e-4, fwd + 1e-4):
        g = replace(plant.stewart, home_offset_m=float(off))
        with pytest.raises(ParameterError, match="stewart.home_offset_m") as err:
            Stewart.from_plant(replace(plant, stewart=g))
        assert f"{back:.4g}" in str(err.value) and f"{fwd:.4g}" in str(err.value)


def test_rotation_is_orthonormal():
    r = rotation(0.3, -0.2, 0.7)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_ik_fk_round_trip(stewart):
    for q in _random_poses(stewart, 300, 1):
        l = stewart.inverse(q).copy()
        r = stewart.forward(l)
        assert r.converged and np.max(np.abs(r.pose[:3] - q[:3])) < 1e-9 and np.max(np.abs(r.pose[3:] - q[3:])) < 1e-9


def test_jacobian_against_finite_differences(stewart):
    for q in _random_poses(stewart, 30, 2):
        j = stewart.jacobian(q).copy()
        num = np.empty((6, 6))
        h = 1e-6
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            num[:, k] = (stewart.inverse(q + e).copy() - stewart.inverse(q - e).copy()) / (2 * h)
        np.testing.assert_allclose(j, num, atol=1e-8)


def test_fk_from_the_previous_tick_converges_fast(stewart):
    # a pose moving at 0.25 m/s and 0.5 rad/s, sampled at 500 Hz: FK from the last pose
    rng = np.random.default_rng(3)
    for q in _random_poses(stewart, 100, 4):
        step = np.r_[rng.normal(0, 0.25 / 500, 3), rng.normal(0, 0.5 / 500, 3)]
        r = stewart.forward(stewart.inverse(q + step).copy(), q)
        assert r.converged and r.iterations <= 6
        assert np.max(np.abs(r.pose - (q + step))) < 1e-9


def test_stroke_checks(stewart):
    q = stewart.home.copy()
    assert stewart.reachable(q, margin_m=0.005)
    # +250 mm from the mid-stroke pose is beyond the x stroke of Table 1's legs (home stands
    # [stewart] home_offset_m back from it, so the same bound is 330 mm from home)
    q[0] = stewart.mid_stroke_height_m + 0.25
    assert not stewart.reachable(q)
    q[0] = stewart.home[0] + 0.25      # from home 80 mm back, +250 mm is within it
    assert stewart.reachable(q)
    assert not stewart.within_stroke(np.full(6, stewart.length_max_m - 0.001), margin_m=0.005)
    r = stewart.forward(np.full(6, np.nan))
    assert not r.converged


def test_leg_lengths_against_scipy_rotations(stewart):
    """l_i = |p + R b_i - a_i| (eq. 11) with R from scipy's intrinsic Z-Y'-X'' Euler angles
    (yaw, pitch, roll): an independent rotation and norm, on both of the package's paths."""
    from scipy.spatial.transform import Rotation

    a, b = stewart.base.T, stewart.platform.T          # 6 x 3 each
    for q in _random_poses(stewart, 20, 5):
        r = Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).as_matrix()
        expect = np.linalg.norm(q[:3] + b @ r.T - a, axis=1)
        np.testing.assert_allclose(stewart.leg_lengths(q.tolist()), expect, rtol=0, atol=1e-12)
        np.testing.assert_allclose(stewart.inverse(q), expect, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(np.array(stewart.jacobian_rows(q.tolist())), stewart.jacobian(q))


def test_forward_tracker_follows_a_moving_pose(stewart):
    """The runtime's chord-Newton FK: along a trajectory at 0.25 m/s and 0.5 rad/s sampled at
    500 Hz, every tick converges to 1e-9 m of leg length within 6 iterations from the last
    pose and agrees with full Newton; the inverse Jacobian is refreshed only now and then."""
    from umbilical_design.laws.platform.forward_tracker import ForwardTracker

    rng = np.random.default_rng(7)
    q = stewart.home.copy()
    tr = ForwardTracker(stewart, q, tol_m=1e-9, max_iter=6)
    direction = np.r_[rng.normal(0, 1, 3), rng.normal(0, 1, 3)]
    direction[:3] *= 0.25 / np.linalg.norm(direction[:3])
    direction[3:] *= 0.5 / np.linalg.norm(direction[3:])
    iters = []
    for k in range(250):                      # 0.5 s: 125 mm and 0.25 rad
        q = q + direction / 500
        assert tr.update(stewart.leg_lengths(q.tolist()))
        assert tr.iterations <= 6 and tr.residual_m <= 1e-9
        iters.append(tr.iterations)
        ref = stewart.forward(stewart.inverse(q), q - direction / 500, tol_m=1e-12)
        np.testing.assert_allclose(tr.pose, ref.pose, atol=2e-9)
    assert max(iters) <= 3
    assert tr.refreshes < 50


def test_forward_tracker_keeps_the_last_pose_on_bad_lengths(stewart):
    from umbilical_design.laws.platform.forward_tracker import ForwardTracker

    tr = ForwardTracker(stewart, stewart.home)
    before = list(tr.pose)
    assert not tr.update([float("nan")] * 6)
    assert tr.pose == before
    assert not tr.update([0.1] * 6)           # no pose has all six legs 0.1 m long
    assert tr.pose == before
    assert tr.update(stewart.leg_lengths(stewart.home.tolist()))


def test_forward_tracker_never_raises_on_numbers(stewart):
    from umbilical_design.laws.platform.forward_tracker import ForwardTracker

    tr = ForwardTracker(stewart, stewart.home)
    for bad in ([1e308] * 6, [float("inf")] * 6, [-1e300, 1e300, 0.0, 0.0, 1.0, 2.0], [0.0] * 6):
        assert not tr.update(bad)
    assert tr.update(stewart.leg_lengths(stewart.home.tolist()))


def test_a_home_offset_outside_the_stroke_stops_the_workspace_command_with_one_line(tmp_path):
    from click.testing import CliRunner

    from umbilical_design.app.cli import main

    from tests.conftest import REPO

    text = (REPO / "examples" / "plant.toml").read_text()
    assert "\nhome_offset_m = -0.080\n" in text
    bad = tmp_path / "plant.toml"
    bad.write_text(text.replace("\nhome_offset_m = -0.080\n", "\nhome_offset_m = -0.5\n"))
    res = CliRunner().invoke(main, ["workspace", "--plant", str(bad), "--quiet"])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "stewart.home_offset_m = -0.5" in lines[0] and "Traceback" not in res.output
