"""The simulated vision end to end: the true platform pose and port -> the synthetic camera
frame and three laser ranges (``sim.sensors``, through ``vision.synthetic``) -> the runtime's
chain (``vision.chain``, eqs. 1-10) -> the port estimate, within what the noise explains."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from umbilical_design.laws.platform.stewart import Stewart
from umbilical_design.runtime import Measurement
from umbilical_design.sim.sensors import SensorSettings, SensorSuite, target_angles
from umbilical_design.laws.vision.chain import VisionChain


def _truth(pose, port_pose):
    return SimpleNamespace(t_s=0.0, pose=np.asarray(pose, float), leg_lengths_m=np.zeros(6),
                           load_pressures_pa=np.zeros(6), plate_wrench=np.zeros(6),
                           port_pose=tuple(port_pose), latched=False)


def _frames(plant, settings, pose, port_pose, n, seed=0):
    """n raw frames (x_d, y_d, gamma, d1, d2, d3) as the runtime receives them."""
    r = plant.rates
    suite = SensorSuite(plant.vision, servo_hz=r.servo_hz, force_hz=r.force_hz, vision_hz=r.vision_hz,
                        settings=settings, seed=seed)
    m = Measurement()
    out, last = [], -math.inf
    truth = _truth(pose, port_pose)
    for k in range(n * suite.vision_period + suite.vision_latency + 1):
        suite.measure(k, truth, m)
        if m.vision_t_s != last:
            last = m.vision_t_s
            out.append(np.concatenate([m.camera_target, m.laser_ranges_m]))
    return np.array(out[:n])


def _cases(plant, rng, n):
    home = Stewart.from_plant(plant).home
    for _ in range(n):
        pose = home + np.r_[rng.uniform(-0.03, 0.03), rng.uniform(-0.08, 0.08, 2), rng.uniform(-0.03, 0.03, 3)]
        port = np.r_[pose[0] + rng.uniform(0.1, 0.6), pose[1:3] + rng.uniform(-0.05, 0.05, 2), 0.0, 0.0, 0.0]
        yield pose, port


def test_a_square_on_port_is_recovered_exactly_without_noise(plant):
    """Platform and port level: the target faces the camera squarely, where eqs. 1-6 are exact."""
    quiet = SensorSettings.for_plant(plant, vision_noise_px=0.0, laser_noise_m=0.0, vision_dropout=0.0)
    chain = VisionChain(plant.vision)
    for pose, port in _cases(plant, np.random.default_rng(4), 40):
        pose[3:] = 0.0
        raw = _frames(plant, quiet, pose, port, 1)[0]
        assert chain.port_offset(*raw, pose) == ""
        np.testing.assert_allclose(pose[:3] + chain.offset, port[:3], rtol=0, atol=1e-9)


def test_a_tilted_port_is_recovered_within_the_chains_first_order_error(plant):
    """eqs. 4-6 scale the image offset at the axis, not at the target centre: the error is about
    the target's lateral offset from the optical axis times the tilt (vision.chain's doc)."""
    quiet = SensorSettings.for_plant(plant, vision_noise_px=0.0, laser_noise_m=0.0, vision_dropout=0.0)
    chain = VisionChain(plant.vision)
    rng = np.random.default_rng(5)
    for pose, port in _cases(plant, rng, 40):
        port[3:] = rng.uniform(-0.03, 0.03, 3)          # the port rolled, pitched and yawed
        alpha, beta, _ = target_angles(plant.vision, pose, port)
        raw = _frames(plant, quiet, pose, port, 1)[0]
        assert chain.port_offset(*raw, pose) == ""
        lateral = math.hypot(port[1] - pose[1], port[2] - pose[2] - plant.vision.camera_position_m[2]) + 0.2
        bound = 2.0 * lateral * max(abs(alpha), abs(beta)) + 1e-9
        assert np.max(np.abs(pose[:3] + chain.offset - port[:3])) <= bound


def test_the_port_estimate_scatters_as_the_camera_and_laser_noise_predict(plant):
    """Predicted: J diag(sigma^2) J^T with J the chain's Jacobian by central differences (an
    independent linearisation); measured: the covariance over 600 noisy frames. Std per axis
    within 15 % (the sampling error of a std over 600 samples is ~3 %), the mean within 4 sigma/sqrt(n)."""
    s = SensorSettings.for_plant(plant, vision_noise_px=0.5, laser_noise_m=3.3e-4, vision_dropout=0.0)
    pose, port = next(_cases(plant, np.random.default_rng(6), 1))
    chain = VisionChain(plant.vision)
    exact = _frames(plant, SensorSettings.for_plant(plant, vision_noise_px=0.0, laser_noise_m=0.0, vision_dropout=0.0),
                    pose, port, 1)[0]

    def offset(raw):
        assert chain.port_offset(*raw, pose) == ""
        return np.array(chain.offset)

    jac = np.zeros((3, 6))
    for i, h in enumerate((1e-3, 1e-3, 1e-6, 1e-7, 1e-7, 1e-7)):
        d = np.zeros(6)
        d[i] = h
        jac[:, i] = (offset(exact + d) - offset(exact - d)) / (2 * h)
    sigma = np.array([0.5, 0.5, 0.0, 3.3e-4, 3.3e-4, 3.3e-4])
    predicted = np.sqrt(np.diag(jac @ np.diag(sigma ** 2) @ jac.T))
    est = np.array([offset(raw) for raw in _frames(plant, s, pose, port, 600, seed=11)])
    err = pose[:3] + est - port[:3]
    np.testing.assert_allclose(err.std(axis=0), predicted, rtol=0.15)
    assert np.all(np.abs(err.mean(axis=0)) <= 4 * predicted / math.sqrt(len(err)) + 1e-6)
    assert predicted.max() < 5e-3               # and the noise is millimetres, not centimetres


def test_frames_come_at_the_vision_rate_late_by_the_latency_and_drop_out(plant):
    r = plant.rates
    s = SensorSettings.for_plant(plant, vision_dropout=0.2, vision_latency_s=0.02, vision_outage_s=(2.0, 3.0))
    suite = SensorSuite(plant.vision, servo_hz=r.servo_hz, force_hz=r.force_hz, vision_hz=r.vision_hz,
                        settings=s, seed=3)
    pose, port = next(_cases(plant, np.random.default_rng(7), 1))
    truth = _truth(pose, port)
    m = Measurement()
    stamps, arrivals = [], []
    for k in range(int(5 * r.servo_hz)):
        prev = m.vision_t_s
        suite.measure(k, truth, m)
        if m.vision_t_s != prev:
            stamps.append(m.vision_t_s)
            arrivals.append(m.t_s)
    stamps, arrivals = np.array(stamps), np.array(arrivals)
    period = 1.0 / r.vision_hz
    np.testing.assert_allclose(np.round(stamps / period) * period, stamps, atol=1e-9)   # on the frame clock
    np.testing.assert_allclose(arrivals - stamps, 0.02, atol=1e-9)                       # the latency
    assert not np.any((stamps >= 2.0) & (stamps < 3.0))                                  # the outage
    kept = np.sum(stamps < 2.0) / (2.0 / period)
    assert 0.65 < kept < 0.95                                                            # ~80 % kept


def test_the_force_plate_samples_at_its_rate_with_its_bias_and_one_spike(plant):
    r = plant.rates
    # force_filter_hz = 0: the instantaneous wrench (the plate's anti-aliasing: tests/sim/test_sensor_section.py)
    s = SensorSettings.for_plant(plant, force_noise_n=0.0, force_bias_n=2.0, force_latency_s=0.002, force_spike=(1.0, 900.0),
                       force_filter_hz=0.0)
    suite = SensorSuite(plant.vision, servo_hz=r.servo_hz, force_hz=r.force_hz, vision_hz=r.vision_hz,
                        settings=s, seed=3)
    pose, port = next(_cases(plant, np.random.default_rng(8), 1))
    truth = _truth(pose, port)
    m = Measurement()
    seen = {}
    for k in range(int(2 * r.servo_hz)):
        suite.measure(k, truth, m)
        truth.plate_wrench = np.array([10.0, 0, 0, 0, 0, 0])      # tared at 0 on the first sample
        seen.setdefault(m.force_t_s, (m.t_s, m.force_n[0]))
    stamps = np.array(sorted(t for t in seen if t >= 0.0))      # (before the run: a tared zero)
    np.testing.assert_allclose(np.diff(stamps), 1.0 / r.force_hz, atol=1e-9)
    values = np.array([seen[t][1] for t in stamps])
    assert np.sum(values == 900.0) == 1 and seen[1.0][1] == 900.0
    np.testing.assert_allclose(values[values != 900.0][1:], 12.0)
    assert values[0] == 2.0                     # the tare sample: only the bias
    assert all(abs(seen[t][0] - t - 0.002) < 1e-9 for t in stamps[1:])


def test_the_idealised_force_sensor_reads_the_contact_alone(plant):
    """--force-sensor contact: the connector's push on the port (minus the wrench on the
    connector), no inertial force; the plate: what the world's plate measures, tared."""
    r = plant.rates
    pose, port = next(_cases(plant, np.random.default_rng(9), 1))
    for reads, expected in (("contact", 25.0), ("plate", 7.0)):
        s = SensorSettings.for_plant(plant, force_noise_n=0.0, force_latency_s=0.0, force_reads=reads, force_filter_hz=0.0)
        suite = SensorSuite(plant.vision, servo_hz=r.servo_hz, force_hz=r.force_hz, vision_hz=r.vision_hz,
                            settings=s, seed=0)
        truth = _truth(pose, port)
        truth.contact_wrench = np.zeros(6)
        truth.plate_wrench = np.array([100.0, 0, 0, 0, 0, 0])          # at rest: the tare
        m = Measurement()
        suite.measure(0, truth, m)
        truth.contact_wrench = np.array([-25.0, 0, 0, 0, 0, 0])        # on the connector, from the port
        truth.plate_wrench = np.array([107.0, 0, 0, 0, 0, 0])
        suite.measure(suite.force_period, truth, m)
        assert m.force_n[0] == pytest.approx(expected)


def test_a_port_out_of_the_cameras_view_gives_no_frame_not_a_wild_one(plant):
    """The port 400 mm to the side at 200 mm range (the return home while the port sways on):
    the synthetic target falls outside the image, so the camera reports nothing -- the frames are
    dropped (counted), the measurement keeps no new stamp -- instead of a target centre outside the
    image, which the runtime's screen stops on as malformed data."""
    home = Stewart.from_plant(plant).home
    quiet = SensorSettings.for_plant(plant, vision_noise_px=0.0, laser_noise_m=0.0, vision_dropout=0.0)
    r = plant.rates
    suite = SensorSuite(plant.vision, servo_hz=r.servo_hz, force_hz=r.force_hz, vision_hz=r.vision_hz,
                        settings=quiet, seed=0)
    port = np.r_[home[0] + 0.2, home[1] + 0.4, home[2], 0.0, 0.0, 0.0]
    x_d, y_d, *_ = __import__("umbilical_design.laws.vision.synthetic", fromlist=["frame_for_port"]).frame_for_port(
        plant.vision, home, port[:3], *target_angles(plant.vision, home, port))
    assert abs(x_d) > plant.vision.image_half_width_px or abs(y_d) > plant.vision.image_half_height_px
    m = Measurement()
    truth = _truth(home, port)
    for k in range(10 * suite.vision_period + suite.vision_latency + 1):
        suite.measure(k, truth, m)
    assert suite.frames_taken == 0 and suite.frames_dropped >= 10
    assert m.vision_t_s == -math.inf
