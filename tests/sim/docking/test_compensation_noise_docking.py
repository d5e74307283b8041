"""The flow compensation under the declared LVDT noise, in the docking simulation: the section 5
rig (2 kHz servo, 2.2 um of LVDT noise) held still at home. With eq. 23's branch switched by
the sign of each noisy command (the plant's 0.02 V floor as the deadband) the noise rectified
into a negative flow-pressure coefficient and the force screen stopped the run at 0.47 s on
402 N; with the deadband the gain file derives from the noise path (3 sigma of the valve
command, ``verify.compensation_deadband``) the run stays quiet. (That was with home at
mid-stroke; at the home the rig has now, 75 mm back, both stay quiet: see the test.)"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.sim.docking_job import run_docking
from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides
from umbilical_design.sim.docking_result import COLUMNS
from umbilical_design.design.coupled.deadband import NOISE_DEADBAND_SIGMA, command_rms_v

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


def _at_rest(gf, duration_s=1.2, deadband_v=None):
    """The run held still at home; ``deadband_v`` replaces the runtime's compensation deadband
    (past the refusal: check-gains re-derives the stored one)."""
    from umbilical_design.runtime import Controller

    sc = with_overrides(SCENARIOS["tracking"], duration_s=duration_s, port_start_m=(0.2, 0.0, 0.0),
                        sway_amplitude_m=(0.0, 0.0, 0.0))
    ctl = Controller(gf, plant=gf.plant, force_sensor="plate", allow_unproven=True)
    if deadband_v is not None:
        ctl.legs.comp = dataclasses.replace(ctl.legs.comp, deadband_v=deadband_v)
    return run_docking(gf, sc, controller=ctl, end_on_safe_stop=True)


def test_the_stored_deadband_is_3_sigma_of_the_noise_paths_command():
    gf = load_gainfile("examples/section5/gains.toml")
    h = gf.hydraulic
    s = command_rms_v(gf.plant, h)
    assert 0.1 < s < 0.5                        # the noise path's 0.19-0.26 V over the workspace
    assert h.compensation_deadband_v == pytest.approx(NOISE_DEADBAND_SIGMA * s, rel=1e-9)


def test_section5_rig_holds_still_with_the_derived_deadband_and_with_the_sign_switch():
    gf = load_gainfile("examples/section5/gains.toml")
    run = _at_rest(gf)
    assert run.transitions[-1].t_s < 0.1, run.transitions[-1]            # still in the approach at 1.2 s
    # no growth: the raw plate Fx (the 240 kg front part's inertia included; measured 37 N RMS
    # over 0.1-0.3 s, 30-50 N later) stays within 1.5 times its first window's RMS
    early, late = _rms(run, 0.1, 0.3), _rms(run, 0.6, 1.2)
    assert late < 1.5 * early, (early, late)
    # the plant's 0.02 V floor as the deadband, the sign switch: with home at mid-stroke and the
    # per-leg law placed for eq. 24's no-load flow gain it was a growing oscillation (the raw plate
    # 693 N RMS against 45 over 0.3-1.2 s; before the front accelerometer the force screen stopped
    # it at 0.47 s on 402 N). With home 75 mm back ([stewart] home_offset_m) and the law placed for
    # the single-rod legs' largest flow gain (dynamics.flow_gain) it stays quiet (measured: see the
    # assert below). The derived deadband stays required where the noise path says so, over the
    # whole workspace: check-gains' coupled.compensation_deadband, not this run.
    floor = gf.plant.compensation.deadband_fraction * gf.plant.valve.input_max_v
    bad = _at_rest(gf, deadband_v=floor)
    assert bad.transitions[-1].t_s < 0.1, bad.transitions[-1]
    assert _rms(bad, 0.3, 1.2) < 1.5 * _rms(bad, 0.1, 0.3)


def _rms(run, t0, t1):
    c = {k: i for i, k in enumerate(COLUMNS)}
    t = run.data[:, c["t_s"]]
    fx = run.data[(t > t0) & (t <= t1), c["plate_fx_n"]]
    return float(np.sqrt(np.nanmean(fx**2)))
