"""Property test of the runtime: 10^4 random measurement streams, started from the
controller in every phase, with clock jumps, backward and future stamps, vision jumps and
freezes, non-finite and garbage values. On every tick: the tick never raises (no "internal
error" either), the valve commands are finite and within +-input_max, the reference moves at
most its rate limit; from the first tick a stream is unsafe on, the controller is in the safe
stop."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO
from tests.runtime.face_contact import face_contact_gains

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

STREAMS = 10_000
TICKS = 16
VISION_PHASES = (Phase.APPROACH, Phase.DOCKING, Phase.FOLLOWING)

# kind -> (unsafe in every phase, unsafe only in the phases that use vision)
KINDS = {
    "clock_jump": True, "clock_back": True, "clock_stall": True, "clock_nan": True,
    "force_future": True, "force_back": True, "force_nan": True, "force_huge": True,
    "vision_future": True, "vision_back": True, "vision_nan": True,
    "legs_nan": True, "legs_huge": True, "pressure_inf": True, "pressure_huge": True, "request": True,
    "vision_jump": False, "vision_freeze": False, "offset_huge": False,
}
NAMES = list(KINDS)


@pytest.fixture(scope="module")
def snapshots():
    """(controller, measurement state) copies in each phase of a closed-loop docking."""
    gains = face_contact_gains(load_gainfile(REPO / "examples" / "gains.toml"))     # pinless plants (face_contact)
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.004, -0.003]), force_noise_n=0.05)
    m = Measurement()
    snaps = []
    latch_at = None
    for k in range(500 * 9):
        plant.measure(m)
        m.request = {10: "dock"}.get(k, "")
        phase = c.machine.phase
        if phase == Phase.DOCKING and latch_at is None and plant.t_s > 4.0:
            latch_at = k
        m.latched = latch_at is not None and k < latch_at + 1500
        if latch_at is not None and k == latch_at + 1600:
            m.request = "undock"
        c.tick(m)
        plant.step(c.cmd.valve_v)
        if k % 97 == 0 and c.started:
            snaps.append((copy.deepcopy(c), _state(m)))
    phases = {s[0].machine.phase for s in snaps}
    assert {Phase.PREPARATION, Phase.APPROACH, Phase.DOCKING, Phase.FOLLOWING, Phase.RETURNING} <= phases, phases
    return gains, snaps


def _state(m):
    return (m.t_s, m.leg_lengths_m.copy(), m.force_n.copy(), m.force_t_s, m.port_offset_m.copy(), m.vision_t_s,
            m.latched)


def test_random_streams_never_raise_stay_bounded_and_stop_where_unsafe(snapshots):
    gains, snaps = snapshots
    rng = np.random.default_rng(20261216)
    u_max = gains.hydraulic.input_max_v
    dt = 1.0 / gains.rates.servo_hz
    rt = gains.runtime
    step_max = np.array([rt.reference_speed_max_m_s * dt] * 3 + [rt.rotation_speed_max_rad_s * dt] * 3) * (1 + 1e-9)
    counts = {k: 0 for k in NAMES}
    stopped = 0
    m = Measurement()
    for stream in range(STREAMS):
        base, (t0, legs, force, tf0, offset, tv0, latched) = snaps[rng.integers(len(snaps))]
        kind = NAMES[rng.integers(len(NAMES))]
        counts[kind] += 1
        c = copy.deepcopy(base, {id(base.gains): base.gains, id(base.stewart): base.stewart, id(base.loop): base.loop})
        phase0 = c.machine.phase
        n = TICKS if kind != "vision_freeze" else int(1.2 * gains.limits.vision_timeout_s / dt) + 5
        k0 = int(rng.integers(0, min(n, TICKS)))
        one_shot = rng.random() < 0.5
        ref = np.array(c.reference.ref)
        unsafe_from = None
        t, tf, tv = t0, tf0, tv0
        frozen = kind == "vision_freeze"
        for k in range(n):
            t = t + dt
            tf_seen, tv_seen = tf, tv             # the stamps the controller saw last
            if k % 5 == 0:
                tf = t
            if k % 20 == 0 and not (frozen and k >= k0):
                tv = t
            m.t_s, m.force_t_s, m.vision_t_s = t, tf, tv
            m.leg_lengths_m[:] = legs
            m.force_n[:] = force
            m.port_offset_m[:] = offset
            m.load_pressures_pa[:] = np.nan
            m.latched = latched
            m.request = ""
            bad = k >= k0 and (k == k0 or not one_shot or frozen)
            if bad:
                _corrupt(kind, m, rng, dt, tf_seen, tv_seen)
                if kind == "clock_jump" or kind == "clock_back":
                    t = m.t_s                     # the clock stays moved
            phase_before = c.machine.phase
            cmd = c.tick(m)
            if bad and unsafe_from is None:
                if KINDS[kind]:
                    unsafe_from = k
                elif kind == "vision_freeze":
                    if phase_before in VISION_PHASES and m.t_s - m.vision_t_s > gains.limits.vision_timeout_s:
                        unsafe_from = k
                elif phase_before in VISION_PHASES:
                    unsafe_from = k
            where = f"stream {stream} ({kind} from tick {k0}, {phase0.name}) tick {k}"
            assert not cmd.fault.startswith("internal error"), where + ": " + cmd.fault
            assert np.all(np.isfinite(cmd.valve_v)) and np.all(np.abs(cmd.valve_v) <= u_max), where
            new = cmd.pose_reference
            assert np.all(np.abs(new - ref) <= step_max), f"{where}: reference step {np.abs(new - ref)}"
            ref = new.copy()
            if unsafe_from is not None:
                assert cmd.phase == Phase.SAFE_STOP, f"{where}: {kind} did not stop ({cmd.phase.name}, {cmd.fault!r}, {m.request!r}, {c.started})"
        stopped += unsafe_from is not None
    assert min(counts.values()) > STREAMS / len(NAMES) / 2
    assert stopped > STREAMS / 2


def _corrupt(kind, m, rng, dt, tf, tv):
    """Corrupt ``m`` by ``kind``; ``tf``, ``tv``: the stamps the controller saw on the previous tick."""
    leg = int(rng.integers(6))
    if kind == "clock_jump":
        m.t_s += float(rng.choice([dt * 2, 0.05, 1.0, 10.0, 1e6]))
    elif kind == "clock_back":
        m.t_s -= float(rng.choice([dt * 2, 0.05, 1.0, 1e6]))
    elif kind == "clock_stall":
        m.t_s -= dt
    elif kind == "clock_nan":
        m.t_s = float(rng.choice([math.nan, math.inf, -math.inf]))
    elif kind == "force_future":
        m.force_t_s = m.t_s + float(rng.choice([0.0025, 0.1, 10.0]))
    elif kind == "force_back":
        m.force_t_s = tf - float(rng.choice([0.0025, 0.01]))
    elif kind == "force_nan":
        m.force_n[leg] = float(rng.choice([math.nan, math.inf, -math.inf]))
    elif kind == "force_huge":
        m.force_n[int(rng.integers(3))] = float(rng.choice([1e3, -1e4, 1e300]))
    elif kind == "vision_future":
        m.vision_t_s = m.t_s + float(rng.choice([0.0025, 0.1, 10.0]))
    elif kind == "vision_back":
        m.vision_t_s = tv - float(rng.choice([0.0025, 0.04]))
    elif kind == "vision_nan":
        if rng.random() < 0.5:
            m.port_offset_m[int(rng.integers(3))] = math.nan
        else:
            m.vision_t_s = float(rng.choice([math.nan, math.inf]))
    elif kind == "legs_nan":
        m.leg_lengths_m[leg] = float(rng.choice([math.nan, math.inf]))
    elif kind == "legs_huge":
        m.leg_lengths_m[leg] = float(rng.choice([-1.0, 0.0, 5.0, 1e300]))
    elif kind == "pressure_inf":
        m.load_pressures_pa[leg] = float(rng.choice([math.inf, -math.inf]))
    elif kind == "pressure_huge":
        m.load_pressures_pa[leg] = float(rng.choice([-1e300, 1e9, 1e300]))
    elif kind == "request":
        m.request = ["garbage", "DOCK", "reset ", "\x00"][int(rng.integers(4))]
    elif kind == "vision_jump":
        d = rng.normal(size=3)
        m.port_offset_m += d / np.linalg.norm(d) * float(rng.choice([0.03, 0.1, 1.0]))
        m.vision_t_s = m.t_s                      # a new frame
    elif kind == "vision_freeze":
        pass                                      # the stream stops advancing the stamp (above)
    elif kind == "offset_huge":
        m.port_offset_m[int(rng.integers(3))] = float(rng.choice([1e3, -1e300]))
        m.vision_t_s = m.t_s
