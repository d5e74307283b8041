"""The runtime controller in closed loop, as a rig's real-time process would call it.

    .venv/bin/python examples/runtime_docking.py [GAINS] [--plant PLANT]
                                       (default: examples/gains.toml, examples/plant.toml)

Loads the gain file once (the runtime checks it against the rig's plant file and re-runs
check-gains' criteria, the coupled proof among them; ``--trusted-key PUB`` instead of the plant
file: the gate's signed attestation GAINS.att, as on a rig), then ticks at the servo rate against the simulated rig (``sim.reference_plant.ReferencePlant``:
eq. 14's 600 kg platform on six nonlinear legs; on the machine the Measurement is filled from the
sensors):
a dock request, the approach to a port 30 mm ahead and 8 mm / 4 mm off to the side (stiffer
than the gain file's initial estimate: 15 000 N/m against 10 000), contact,
adaptive force control to f_r, a latch, following, undock, return home. Prints every phase
transition with its reason and the tick cost.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from umbilical_design.runtime import Controller, Measurement
from umbilical_design.sim.reference_plant import ReferencePlant


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="runtime_docking.py", description=__doc__.splitlines()[0])
    ap.add_argument("gains", nargs="?", type=Path, default=Path(__file__).parent / "gains.toml",
                    help="gain file to run (default: examples/gains.toml); it must pass check-gains")
    ap.add_argument("--plant", type=Path, default=Path(__file__).parent / "plant.toml",
                    help="the rig's plant file the gain file is checked against (default: examples/plant.toml)")
    ap.add_argument("--trusted-key", type=Path, action="append", default=None,
                    help="activate under the attestation GAINS.att signed by this public key (keygen's .pub) "
                         "instead of checking against --plant")
    args = ap.parse_args(argv[1:])
    from umbilical_design.core.errors import GainFileError, ParameterError
    try:
        # ReferencePlant's force sensor reads the contact force alone (no force plate with
        # the 240 kg in front of it, as simulate-docking's world has): no inertia to subtract
        trust = ({"trusted_keys": args.trusted_key} if args.trusted_key else {"plant": args.plant})
        ctl = Controller.from_gain_file(args.gains, force_sensor="contact", **trust)
    except (GainFileError, ParameterError) as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 2
    # the file is proven on the coupled platform (from_gain_file refused it otherwise): run it there
    print(f"plant: the coupled platform (eq. 14), leg law '{ctl.gains.hydraulic.decoupling}'")
    plant = ReferencePlant(gains=ctl.gains, port_m=ctl.stewart.home[:3] + np.array([0.03, 0.008, -0.004]),
                port_stiffness_n_per_m=1.5e4, force_noise_n=0.05)
    m = Measurement()
    rate = ctl.rates.servo_hz
    ctl.prepare_realtime()           # what activation made frozen; no collection inside a tick
    cost = []
    for k in range(int(12 * rate)):
        plant.measure(m)
        t = plant.t_s
        m.request = "dock" if k == 10 else ("undock" if 8.0 <= t < 8.1 else "")
        m.latched = 5.0 <= t < 7.9                 # the docking device reports the latch
        t0 = time.perf_counter()
        cmd = ctl.tick(m)
        cost.append(time.perf_counter() - t0)
        plant.step(cmd.valve_v)
        if abs(t - 4.9) < 0.5 / rate:
            # the estimator's x is measured from where the force loop engaged (at the port), so
            # k_e~ adapts slowly here and x_e~ does the work (impedance.adaptive: the origin)
            print(f"t = {t:5.2f} s  contact force {plant.contact_force():.3f} N (f_r 10 N), "
                  f"k_e~ = {cmd.k_e_estimate_n_per_m:.1f} N/m, x_e~ = {cmd.x_e_estimate_m:.5f} m "
                  f"(port at {plant.port_m[0]:.5f} m)")
    for tr in ctl.machine.log:
        print(f"t = {tr.t_s:5.2f} s  {tr.source.name:>11} -> {tr.target.name:<11} {tr.reason}")
    c = np.array(cost) * 1e6
    print(f"tick: median {np.median(c):.1f} us, p99 {np.percentile(c, 99):.1f} us, max {c.max():.0f} us "
          f"of the {1e6 / rate:.0f} us period ({len(c)} ticks, each timed alone: the simulated rig's step "
          f"is not in it; a normal process under this machine's load, not a real-time one: docs/deploy.md)")
    return 0 if ctl.machine.phase.name == "PREPARATION" else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
