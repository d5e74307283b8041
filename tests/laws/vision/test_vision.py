"""Vision/laser pose fusion: a synthetic camera and laser geometry recovered."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.laws.platform.stewart import rotation
from umbilical_design.laws.vision import pose as vp

LASERS = np.array([[0.05, 0.0], [-0.025, 0.0433], [-0.025, -0.0433]])  # 50 mm circle


def test_lasers_recover_the_plane_exactly():
    rng = np.random.default_rng(0)
    for _ in range(200):
        a, b, z = rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0.2, 2.0)
        d = z + LASERS[:, 0] * math.tan(a) + LASERS[:, 1] * math.tan(b)   # hits on the plane
        t = vp.tilt_from_lasers(LASERS, d)
        assert (t.alpha_rad, t.beta_rad, t.z_d_m) == pytest.approx((a, b, z), abs=1e-12)
    with pytest.raises(ValueError, match="collinear"):
        vp.tilt_from_lasers(np.array([[0, 0], [1, 0], [2, 0.0]]), np.ones(3))


def test_corrected_eq1_2_are_a_rotation_of_the_tilt():
    # |(x_c, y_c)| = z_d |(sin a, sin b)| for every roll gamma; the printed form is singular at 45 deg
    t = vp.Tilt(0.1, -0.05, 1.2)
    for g in np.linspace(-math.pi, math.pi, 37):
        x, y, z = vp.camera_in_target(t, g)
        assert math.hypot(x, y) == pytest.approx(1.2 * math.hypot(math.sin(0.1), math.sin(-0.05)), rel=1e-12)
        assert z == pytest.approx(1.2 * math.cos(0.1) * math.cos(-0.05), rel=1e-12)
    # the package's map (sin a, sin b) -> (x_c, y_c), read off column by column, has |det| = z_d^2
    # at every roll -- 45 deg included, where the printed eqs. 1-2 give -z_d^2 cos 2 gamma = 0
    for g in (0.0, math.pi / 4, 1.0, -2.5):
        a, b = 0.1, -0.05
        col_a = np.array(vp.camera_in_target(vp.Tilt(a, 0.0, 1.2), g)[:2]) / math.sin(a)
        col_b = np.array(vp.camera_in_target(vp.Tilt(0.0, b, 1.2), g)[:2]) / math.sin(b)
        assert abs(np.linalg.det(np.column_stack([col_a, col_b]))) == pytest.approx(1.2**2, rel=1e-12)


def test_synthetic_pose_round_trip():
    """Known relative pose -> pinhole image offsets and laser ranges -> recovered position,
    to 1e-9 m (the measurement model is the paper's)."""
    rng = np.random.default_rng(1)
    f = 800.0   # focal length [px] of the synthetic camera
    for _ in range(100):
        tilt = vp.Tilt(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(0.3, 1.5))
        gamma = rng.uniform(-math.pi, math.pi)
        x_true, y_true = rng.uniform(-0.1, 0.1, 2)
        x_c, y_c, z_c = vp.camera_in_target(tilt, gamma)
        x_d, y_d = f * (x_true + x_c) / z_c, f * (y_true + y_c) / z_c        # what the camera sees
        d = tilt.z_d_m + LASERS[:, 0] * math.tan(tilt.alpha_rad) + LASERS[:, 1] * math.tan(tilt.beta_rad)
        got = vp.relative_position(x_d, y_d, gamma, vp.tilt_from_lasers(LASERS, d), f)
        assert got == pytest.approx((x_true, y_true, z_c), abs=1e-9)


def test_frame_chain_eq10():
    t_bp = vp.transform(rotation(0.01, -0.02, 0.03), [1.3, 0.02, -0.01])
    t_pc = vp.transform(np.eye(3), [0.1, 0.2, 0.3])
    t_ct = vp.transform(rotation(0.0, 0.1, 0.0), [0.0, 0.0, 0.8])
    t_to = vp.transform(np.eye(3), [0.0, -0.05, 0.0])
    dx = vp.port_offset_in_base(t_bp, t_pc, t_ct, t_to, [0, 0, 0], [0.2, 0, 0])
    # independent: the point moved frame by frame (p -> R p + t, innermost first), no 4x4 products
    frames = [(rotation(0.01, -0.02, 0.03), np.array([1.3, 0.02, -0.01])), (np.eye(3), np.array([0.1, 0.2, 0.3])),
              (rotation(0.0, 0.1, 0.0), np.array([0.0, 0.0, 0.8])), (np.eye(3), np.array([0.0, -0.05, 0.0]))]
    port = np.zeros(3)
    for r, t in reversed(frames):
        port = r @ port + t
    effector = frames[0][0] @ np.array([0.2, 0.0, 0.0]) + frames[0][1]
    np.testing.assert_allclose(dx, port - effector, atol=1e-14)
