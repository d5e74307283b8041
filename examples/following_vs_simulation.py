"""The following verdicts (impedance-check) against simulation, at three speeds each, for a
gain file's impedance (default: examples/gains.toml).

    .venv/bin/python examples/following_vs_simulation.py [GAINS]

Prints, per speed: the predicted and simulated lateral lag (y, no lateral contact, the port
decelerating at v^2/0.1 m: the worse sign), with the runtime's law (eq. 45 with the port's
motion) and without it (the earlier runtime); and on x the contact force of a port
receding at v: the design simulation without the feedforward against the verdict, and the
runtime's Cartesian impedance with it (speeding up at <= 5 mm/s^2). Simulations:
``umbilical_design.sim.following_runs`` (25 Hz vision, 40 ms latency, 100 Hz force loop,
ideal servo).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="following_vs_simulation.py", description=__doc__.splitlines()[0])
    ap.add_argument("gains", nargs="?", type=Path, default=Path(__file__).parent / "gains.toml",
                    help="gain file whose [impedance] to check (default: examples/gains.toml)")
    args = ap.parse_args(argv[1:])
    from dataclasses import replace

    from umbilical_design.core.errors import GainFileError
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.design.impedance.check import axes_from_section
    from umbilical_design.design.impedance.following import FollowingCase, follow_axis
    from umbilical_design.sim.following_runs import lateral_lag, receding_contact, receding_contact_design_sim

    try:
        gf = load_gainfile(args.gains)
    except GainFileError as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 2
    if gf.impedance is None:
        print(f"Error: {args.gains}: no [impedance] section", file=sys.stderr)
        return 2
    specs = axes_from_section(gf.plant, gf.impedance)
    x, y = specs[0], specs[1]
    base = FollowingCase.from_plant(gf.plant)
    print(f"{args.gains}: y m_d = {y.impedance.m_d:g}, b_d = {y.impedance.b_d:.5g}, k_d = {y.impedance.k_d:g}; "
          f"x b_d = {x.impedance.b_d:.5g}, k_d = {x.impedance.k_d:g}")
    print("y lag [mm]   speed [mm/s]  accel [mm/s^2]   eq.45 predicted  simulated   no-ff predicted  simulated")
    for v in (0.02, 0.05, 0.10):
        a = v * v / 0.1
        row = []
        for ff in (True, False):
            case = replace(base, speed=(0.0, v, 0.0, 0, 0, 0), accel=(0.0, a, 0.0, 0, 0, 0), feedforward=ff)
            row += [follow_axis(y, 1, case).lag_m * 1e3, lateral_lag(y.impedance, v, -a, feedforward=ff) * 1e3]
        print(f"{'':12s} {v * 1e3:12.0f}  {a * 1e3:14.0f}   {row[0]:15.4g}  {row[1]:9.4g}   {row[2]:15.4g}  {row[3]:9.4g}")
    k_e = 1.0e4
    xs = replace(x, k_e_min=k_e, k_e_max=k_e)
    print(f"x contact force [N] at k_e = {k_e:g} N/m, f_r = {xs.f_r:g} N")
    print("  no feedforward (design simulation):  speed [mm/s]  predicted  simulated (final)")
    for v in (0.0005, 0.001, 0.0015):
        case = replace(base, speed=(v, 0, 0, 0, 0, 0), accel=(0.0,) * 6, feedforward=False)
        print(f"{'':39s}{v * 1e3:12.2f}  {follow_axis(xs, 0, case).contact_min_force_n:9.4g}  "
              f"{receding_contact_design_sim(xs.impedance, v, k_e=k_e, f_r=xs.f_r):9.4g}")
    print("  eq. 45 with the port motion (runtime):  speed [mm/s]  predicted f_min (a = 5 mm/s^2)  "
          "simulated least  final")
    for v in (0.01, 0.05, 0.10):
        case = replace(base, speed=(v, 0, 0, 0, 0, 0), accel=(0.005, 0, 0, 0, 0, 0))
        f_min, f_end = receding_contact(xs.impedance, v, 0.005, k_e=k_e, f_r=xs.f_r)
        print(f"{'':42s}{v * 1e3:12.0f}  {follow_axis(xs, 0, case).contact_min_force_n:29.4g}  {f_min:15.4g}  "
              f"{f_end:5.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
