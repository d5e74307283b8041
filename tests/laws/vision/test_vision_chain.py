"""The vision chain the runtime runs (eqs. 1-10 on plain floats) against an independent route:
the exact pinhole camera and laser rays of ``vision.synthetic`` forward, and the frame chain
recomputed with 4 x 4 matrices (``vision.pose.transform`` / ``port_offset_in_base``)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.core.errors import ParameterError
from umbilical_design.laws.platform.stewart import rotation
from umbilical_design.laws.vision import pose as vp
from umbilical_design.laws.vision.chain import VisionChain, target_rotation
from umbilical_design.laws.vision.synthetic import camera_frame, frame_for_port


@pytest.fixture(scope="module")
def vision(plant):
    return plant.vision


def _truth(vision, pose, centre_c, alpha, beta, gamma):
    """The port minus {P}'s origin in {B}, by 4 x 4 transforms (eqs. 7-10)."""
    t_bp = vp.transform(rotation(*pose[3:]), pose[:3])
    t_pc = vp.transform(rotation(*vision.camera_rotation_rad), vision.camera_position_m)
    r_ct = np.array(target_rotation(vp.Tilt(alpha, beta, math.nan), gamma)).reshape(3, 3)
    t_ct = vp.transform(r_ct, centre_c)
    t_to = vp.transform(np.eye(3), vision.port_in_target_m)
    return vp.port_offset_in_base(t_bp, t_pc, t_ct, t_to, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])


def _cases(rng, n, tilt_max):
    for _ in range(n):
        pose = [1.4 + rng.uniform(-0.05, 0.05), *rng.uniform(-0.1, 0.1, 2), *rng.uniform(-0.05, 0.05, 3)]
        z = rng.uniform(0.3, 1.5)
        centre = [z * rng.uniform(-0.2, 0.2), z * rng.uniform(-0.2, 0.2), z]     # inside the image
        a, b = rng.uniform(-tilt_max, tilt_max, 2) if tilt_max else (0.0, 0.0)
        yield pose, centre, a, b, rng.uniform(-math.pi, math.pi)


def test_an_untilted_target_is_recovered_exactly(vision):
    chain = VisionChain(vision)
    for pose, centre, a, b, g in _cases(np.random.default_rng(3), 200, 0.0):
        raw = camera_frame(vision, centre, a, b, g)
        assert chain.port_offset(*raw, pose) == ""
        np.testing.assert_allclose(chain.offset, _truth(vision, pose, centre, a, b, g), rtol=0, atol=1e-12)


@pytest.mark.parametrize("tilt_max, tol_m", [(0.01, 1.0e-3), (0.05, 5.0e-3), (0.2, 2.5e-2)])
def test_a_tilted_target_is_recovered_to_the_papers_approximation(vision, tilt_max, tol_m):
    """Eqs. 4-6 scale the image offset by z_c, the plane's distance on the optical axis, not at
    the target centre: an error of about the target's lateral offset times the tilt. Worst
    errors measured 0.74 mm at 0.01 rad, 4.2 mm at 0.05 rad, 23 mm at 0.2 rad (targets up to
    0.2 z off the axis, 0.3-1.5 m away); on the axis or untilted the chain is exact."""
    chain = VisionChain(vision)
    worst = 0.0
    for pose, centre, a, b, g in _cases(np.random.default_rng(4), 300, tilt_max):
        raw = camera_frame(vision, centre, a, b, g)
        assert chain.port_offset(*raw, pose) == ""
        assert chain.tilt.alpha_rad == pytest.approx(a, abs=1e-12)
        assert chain.tilt.beta_rad == pytest.approx(b, abs=1e-12)
        worst = max(worst, float(np.max(np.abs(np.array(chain.offset) - _truth(vision, pose, centre, a, b, g)))))
    assert worst <= tol_m
    assert worst > tol_m / 20          # the bound is the approximation's, not slack


def test_the_chain_uses_the_papers_corrected_eqs_1_6(vision):
    """On the optical axis, with the tilt only in alpha: eqs. 1-6 give (z_d sin alpha, 0,
    z_d cos alpha) in the plane's frame; turned back to {C} that is the axis point (0, 0, z_d)."""
    chain = VisionChain(vision)
    z_d, a = 0.9, 0.1
    u = vision.laser_offsets_m
    d = [z_d + u[2 * i] * math.tan(a) for i in range(3)]
    assert chain.port_offset(0.0, 0.0, 0.0, *d, [1.4, 0, 0, 0, 0, 0]) == ""
    p = vp.relative_position(0.0, 0.0, 0.0, vp.Tilt(a, 0.0, z_d), vision.focal_length_px)
    assert p == pytest.approx((z_d * math.sin(a), 0.0, z_d * math.cos(a)), abs=1e-12)
    np.testing.assert_allclose(chain.offset, _truth(vision, [1.4, 0, 0, 0, 0, 0], [0.0, 0.0, z_d], a, 0.0, 0.0),
                               atol=1e-12)


def test_frame_for_port_is_the_forward_model_of_the_chain(vision):
    chain = VisionChain(vision)
    rng = np.random.default_rng(5)
    for _ in range(100):
        pose = [1.4, *rng.uniform(-0.05, 0.05, 2), *rng.uniform(-0.03, 0.03, 3)]
        port = np.array(pose[:3]) + [rng.uniform(0.05, 0.6), *rng.uniform(-0.05, 0.05, 2)]
        raw = frame_for_port(vision, pose, port, gamma_rad=rng.uniform(-1, 1))
        assert chain.port_offset(*raw, pose) == ""
        np.testing.assert_allclose(np.array(pose[:3]) + chain.offset, port, atol=1e-12)


@pytest.mark.parametrize("raw, words", [
    ((0.0, 0.0, 0.0, math.nan, 0.8, 0.8), "non-finite"),
    ((0.0, math.inf, 0.0, 0.8, 0.8, 0.8), "non-finite"),
    ((400.0, 0.0, 0.0, 0.8, 0.8, 0.8), "outside the image"),
    ((0.0, -300.0, 0.0, 0.8, 0.8, 0.8), "outside the image"),
    ((0.0, 0.0, 0.0, 0.8, 0.05, 0.8), "laser 2 range"),
    ((0.0, 0.0, 0.0, 0.8, 0.8, 3.5), "laser 3 range"),
    ((0.0, 0.0, 0.0, 0.8, 0.8, 0.8 + 0.075 * math.tan(0.5)), "tilted"),
    ((0.0, 0.0, 40.0, 0.8, 0.8, 0.8), "roll"),
])
def test_implausible_raw_data_are_named_faults_and_write_nothing(vision, raw, words):
    chain = VisionChain(vision)
    assert chain.port_offset(0.0, 0.0, 0.0, 0.8, 0.8, 0.8, [1.4, 0, 0, 0, 0, 0]) == ""
    before = list(chain.offset)
    fault = chain.port_offset(*raw, [1.4, 0, 0, 0, 0, 0])
    assert words in fault
    assert chain.offset == before


@pytest.mark.parametrize("change, field", [
    ({"laser_range_min_m": 3.0}, "vision.laser_range_min_m"),
    ({"laser_offsets_m": (0.0, 0.0, 0.05, 0.0, 0.1, 0.0)}, "vision.laser_offsets_m"),
    ({"focal_length_px": 0.0}, "vision.focal_length_px"),
])
def test_the_vision_section_refuses_impossible_geometry(vision, change, field):
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(vision, **change)
    assert err.value.field == field
