"""The latched following verdict (``impedance-check``'s engaged-admittance rows,
``umbilical_design.design.impedance.latched``) against ``simulate-docking``'s world, at three speeds.

    .venv/bin/python examples/latched_vs_docking.py [GAINS] [--force-sensor plate|contact] [--tolerance F]

Per speed v (y at v, z at 0.8 v: sec. 5.2's ratio; +-100 mm), the `following` scenario is run in the
docking world (the runtime from the gain file, the pins, the latch, the port's 20 kg on its mount,
the coupled hydraulic platform, the sensors) and the peak lateral contact force while latched is
held against the linear model's prediction at the world's mount stiffness ([docking]
mount_stiffness). The model leaves out the platform's coupling, the rotations, the latch's own
spring and the sensors: the world's latched connector already bears a few tens of newtons with the
port standing still (measured in the same run, before the sway starts: the "still" column). The
stated tolerance per axis: |simulated - predicted| <= 25 % of the prediction + that still force.
Exit 1 when a speed is outside it, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path

SPEEDS = (0.04, 0.07, 0.10)      # y [m/s]; z at 0.8 of it


LATCH_BY_S = 12.0
"""The following scenario latches by then (the pins' reach at 2.7 s, then the insertion at 10 mm/s)."""


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="latched_vs_docking.py", description=__doc__.splitlines()[0])
    ap.add_argument("gains", nargs="?", type=Path, default=Path(__file__).parent / "gains.toml")
    ap.add_argument("--force-sensor", choices=("plate", "contact"), default="plate")
    ap.add_argument("--tolerance", type=float, default=0.25,
                    help="relative part of the tolerance per axis (default 0.25; plus the still force)")
    args = ap.parse_args(argv[1:])
    import numpy as np

    from umbilical_design.core.errors import GainFileError, ParameterError
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.design.impedance.check import hydraulic_servo
    from umbilical_design.design.impedance.latched import axes_from_plant, force_delay_s, predicted_peak_force
    from umbilical_design.runtime import Phase
    from umbilical_design.sim.docking_job import run_docking
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides
    from umbilical_design.sim.sensors import SensorSettings

    try:
        gains = load_gainfile(args.gains)
    except (GainFileError, ParameterError) as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 2
    if not 0.0 < args.tolerance < 10.0:
        print(f"Error: --tolerance {args.tolerance}: a fraction in (0, 10)", file=sys.stderr)
        return 2
    plant = gains.plant
    servo = hydraulic_servo(plant, gains.hydraulic)[0]
    delay = force_delay_s(plant.rates.force_hz)
    axes = axes_from_plant(plant)
    k_mount = plant.docking.mount_stiffness
    sensors = SensorSettings.for_plant(plant)
    if args.force_sensor == "contact":
        sensors = replace(sensors, force_reads="contact")
    amp = 0.1
    print(f"{args.gains}: latched following, +-{amp * 1e3:g} mm, the world's mount k = {k_mount[1]:g} N/m, "
          f"tolerance {args.tolerance:.0%} of the prediction + the still force ({args.force_sensor} sensor)")
    print("speed y/z [mm/s]   axis  predicted [N]  simulated [N]  still [N]  ratio   ok")
    ok = True
    for v in SPEEDS:
        speeds = (0.0, v, 0.8 * v)
        base = SCENARIOS["following"]            # the sway starts sway_after_latch_s after the latch
        sc = with_overrides(base, sway_amplitude_m=(0.0, amp, amp), sway_speed_m_s=speeds,
                            duration_s=LATCH_BY_S + base.sway_after_latch_s + 4.0 * amp / (0.8 * v) * 0.8 + 0.5,
                            follow_s=3600.0)
        run = run_docking(gains, sc, sensors=sensors)
        t, ph = run.col("t_s"), run.col("phase")
        latched_t = run.phase_times.get("following", math.inf)
        hold = latched_t + base.sway_after_latch_s
        window = (t > hold) & (ph == int(Phase.FOLLOWING))
        if not window.any():
            print(f"{v * 1e3:5.0f}/{0.8 * v * 1e3:<5.0f}  the connector was not latched while the port swayed "
                  f"(final phase {run.final_phase})")
            ok = False
            continue
        still = (t >= latched_t) & (t < hold) & (ph == int(Phase.FOLLOWING))
        for i in (1, 2):
            f = np.abs(run.col(("contact_fy_n", "contact_fz_n")[i - 1]))
            sim = float(np.max(f[window]))
            f0 = float(np.max(f[still])) if still.any() else 0.0
            pred = predicted_peak_force(axes[i], servo, delay, k_mount[i], speeds[i], amp)
            good = abs(sim - pred) <= args.tolerance * pred + f0
            ok &= good
            print(f"{v * 1e3:5.0f}/{0.8 * v * 1e3:<5.0f}          {'xyz'[i]}  {pred:13.1f}  {sim:13.1f}  {f0:9.1f}  "
                  f"{sim / pred:5.2f}  {'ok' if good else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
