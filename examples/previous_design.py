"""The shipped design beside the previous one (what it must show), on the same scenarios,
in the same run: ``simulate-docking``'s world, the runtime built from each gain file.

    .venv/bin/python examples/previous_design.py [--gains FILE] [--plant FILE] [--force-sensor plate|contact]
                                                 [--scenario NAME ...] [--duration S] [--json]

The previous design is the previous shipped impedance -- b_d = 2540 N s/m and k_d =
2000 N/m on x, y and z (m_d = 5 kg, the rotations as the gain file's), chosen for contact
stability at the stiffest port alone -- run as the runtime then ran it: no feedforward of the
port's motion (eq. 45's X_d' dropped), no engaged admittance and no insertion search
(``[compliance]``): the docking impedance on the tracked port throughout. It fails today's
check-gains (its following verdicts), so its controller is built unverified, for this
comparison only -- never on a machine.

Each scenario is fitted to the rig's proven workspace (``simulate-docking --fit-workspace``, as
the docking proof runs ``inserting``). Prints one row per design and scenario (latched, peak contact force, final phase, home, the
failed criteria). Exit 0 when the shipped design passes every scenario, 1 otherwise (the
previous design is expected to fail; its failures are the point), 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

PREVIOUS_B_D = 2540.0      # N s/m on x, y, z (zeta_d = 12.7 at m_d = 5, k_d = 2000)
PREVIOUS_K_D = 2000.0      # N/m
PREVIOUS_M_D = 5.0         # kg
SCENARIOS = ("inserting", "following", "latched-stop")


def previous_gains(gains):
    """The gain file with the previous design's translational impedance."""
    imp = gains.impedance
    damping = (PREVIOUS_B_D,) * 3 + tuple(imp.damping[3:])
    stiffness = (PREVIOUS_K_D,) * 3 + tuple(imp.stiffness[3:])
    mass = (PREVIOUS_M_D,) * 3 + tuple(imp.mass[3:])
    sections = dict(gains.sections)
    sections["impedance"] = replace(imp, damping=damping, stiffness=stiffness, mass=mass)
    return replace(gains, sections=sections)


def run(gains, scenario: str, *, previous: bool, force_sensor: str, duration_s: float | None, seed: int, plant):
    from umbilical_design.runtime import Controller
    from umbilical_design.sim.docking_job import run_docking
    from umbilical_design.verify.docking_scenarios import SCENARIOS as ALL, with_overrides
    from umbilical_design.sim.sensors import SensorSettings

    from umbilical_design.verify.scenario_workspace import fit_scenario

    # fitted to the rig's proven workspace, as the docking proof runs its scenario
    sc = fit_scenario(gains.plant, with_overrides(ALL[scenario], duration_s=duration_s)).fitted
    sensors = SensorSettings.for_plant(gains.plant)
    if force_sensor == "contact":
        sensors = replace(sensors, force_reads="contact")
    if previous:
        ctl = Controller(gains, unverified_for_tests=True, force_sensor=force_sensor, feedforward=False,
                         compliance=False)
    else:
        ctl = Controller(gains, plant=plant, force_sensor=force_sensor)     # (the rig's plant file)
    return run_docking(gains, sc, sensors=sensors, seed=seed, controller=ctl)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="previous_design.py", description=__doc__.splitlines()[0])
    ap.add_argument("--gains", type=Path, default=Path(__file__).parent / "gains.toml",
                    help="the shipped design's gain file (default: examples/gains.toml)")
    ap.add_argument("--plant", type=Path, default=Path(__file__).parent / "plant.toml",
                    help="the rig's plant file the runtime checks the gain file against (default: examples/plant.toml)")
    ap.add_argument("--force-sensor", choices=("plate", "contact"), default="plate",
                    help="plate: the force plate (the rig); contact: the ideal contact sensor (a diagnostic)")
    ap.add_argument("--scenario", action="append", choices=SCENARIOS,
                    help="scenario(s) to run (default: all three)")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s] (default: the scenario's)")
    ap.add_argument("--seed", type=int, default=0, help="sensor noise seed")
    ap.add_argument("--json", action="store_true", help="one JSON document on stdout (SI)")
    args = ap.parse_args(argv[1:])
    from umbilical_design.core.errors import GainFileError, ParameterError
    from umbilical_design.gainfile.file import load_gainfile

    try:
        gains = load_gainfile(args.gains)
    except (GainFileError, ParameterError) as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 2
    if args.duration is not None and not 0.0 < args.duration <= 3600.0:
        print(f"Error: --duration {args.duration}: a time in (0, 3600] s", file=sys.stderr)
        return 2
    rows, ok = [], True
    for scenario in args.scenario or SCENARIOS:
        for name, g, prev in (("shipped", gains, False), ("previous", previous_gains(gains), True)):
            r = run(g, scenario, previous=prev, force_sensor=args.force_sensor, duration_s=args.duration,
                    seed=args.seed, plant=args.plant)
            failed = [c.name for c in r.criteria() if not c.ok]
            if not prev and failed:
                ok = False
            rows.append({"design": name, "scenario": scenario, "latched": r.latched,
                         "peak_contact_force_n": r.contact["peak_n"], "final_phase": r.final_phase,
                         "returned_home": r.returned_home, "failed": failed,
                         "safe_stop": next((t.reason for t in r.transitions if t.target.name == "SAFE_STOP"), None)})
    if args.json:
        print(json.dumps({"force_sensor": args.force_sensor, "previous": {"b_d_n_s_per_m": PREVIOUS_B_D,
                          "k_d_n_per_m": PREVIOUS_K_D, "m_d_kg": PREVIOUS_M_D, "feedforward": False,
                          "compliance": False}, "runs": rows, "ok": ok}, indent=1))
    else:
        print(f"force sensor: {args.force_sensor}; previous design: b_d = {PREVIOUS_B_D:g} N s/m, k_d = "
              f"{PREVIOUS_K_D:g} N/m on x, y, z, no feedforward, no engaged admittance")
        print(f"{'design':9s} {'scenario':13s} {'latched':7s} {'peak [N]':>9s}  {'final':12s} {'home':5s} failed")
        for r in rows:
            print(f"{r['design']:9s} {r['scenario']:13s} {str(r['latched']):7s} {r['peak_contact_force_n']:9.1f}  "
                  f"{r['final_phase']:12s} {str(r['returned_home']):5s} {', '.join(r['failed']) or '-'}"
                  + (f"  (safe stop: {r['safe_stop']})" if r["safe_stop"] else ""))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
