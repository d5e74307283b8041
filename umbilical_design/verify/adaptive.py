"""[adaptive]: the estimator's gains and bounds held to stated criteria, and its proving
simulation re-run from the stored inputs and compared with the stored evidence.

Criteria (each a named check):

- ``adaptive.bounds``: the k_e~ bounds contain the x-axis environment range (else the
  projection can raise V);
- ``adaptive.initial_estimate``: k_e~(0) inside those bounds AND inside the plant's x-axis
  environment range (an initial estimate is a plausible stiffness of the port);
- ``adaptive.discrete_stability``: dt <= 2/(gamma1 x_max^2 + gamma2) (V cannot rise in contact);
- ``adaptive.step_gain``: (gamma1 x_max^2 + gamma2) dt <= 1, the per-tick correction of the
  gradient update is at most the whole error (between 1 and 2 it converges oscillating, a
  proof the sampled estimator would only just hold); x_max is the stroke, dt the force period;
- ``adaptive.rate``: the proving run used the rig's force-loop period;
- ``adaptive.contact_gate``: 3 sigma of the force-sensor noise <= gate < f_r (below the noise
  the estimator adapts on noise out of contact; at f_r or above it never adapts in contact);
- ``adaptive.noise``: the proving run's sensor noise at least the plant's;
- ``adaptive.scenario``: a static port (what the re-simulation runs) with the hydraulic servo;
- ``adaptive.resimulated``: the run re-simulated; its final force, settling time, V(0) and
  V(end) equal the stored ones (1e-6 relative);
- ``adaptive.physics``: the re-simulated run stays finite, keeps contact once made and stays
  below the contact force limit;
- ``adaptive.lyapunov``, ``adaptive.settled``: V(end) <= V(0); settled within 1 % of f_r.
"""

from __future__ import annotations

import math

from ..gainfile.file import GainFile
from .checks import REL, REL_EVIDENCE, Checks, close as _close


def verify_adaptive(gf: GainFile, c: Checks) -> None:
    a, plant = gf.adaptive, gf.plant
    env = plant.environment
    lo, hi = env.stiffness_min[0], env.stiffness_max[0]
    inside = a.stiffness_min <= lo and a.stiffness_max >= hi
    c.add("adaptive.bounds", inside, [a.stiffness_min, a.stiffness_max], [lo, hi],
          f"k_e~ bounds [{a.stiffness_min:g}, {a.stiffness_max:g}] N/m must contain the x-axis environment range "
          f"[{lo:g}, {hi:g}] N/m (else the projection can raise V)")
    init_ok = a.stiffness_min <= a.k_e_initial <= a.stiffness_max and lo <= a.k_e_initial <= hi
    c.add("adaptive.initial_estimate", init_ok, a.k_e_initial, [max(a.stiffness_min, lo), min(a.stiffness_max, hi)],
          f"k_e~(0) = {a.k_e_initial:g} N/m must lie within the bounds and the x-axis environment range "
          f"[{lo:g}, {hi:g}] N/m")
    fr = gf.impedance.desired_force[0] if gf.impedance is not None else plant.impedance.desired_force[0]
    c.add("adaptive.desired_force", _close(a.desired_force_n, fr, REL), a.desired_force_n, fr,
          f"f_r = {a.desired_force_n:g} N, the impedance's x-axis f_r = {fr:g} N")
    x_max = plant.cylinder.stroke_m
    rate = a.gamma1 * x_max**2 + a.gamma2
    if gf.rates is not None:
        dt = 1.0 / gf.rates.force_hz
        limit = 2.0 / rate
        c.add("adaptive.discrete_stability", dt <= limit, dt, limit,
              f"estimator period 1/force_hz = {dt:g} s; V cannot rise in contact for dt <= 2/(gamma1 x^2 + gamma2) "
              f"= {limit:.4g} s with |x| up to the stroke {x_max:g} m")
        c.add("adaptive.step_gain", rate * dt <= 1.0, rate * dt, 1.0,
              f"per-tick estimator gain (gamma1 x_max^2 + gamma2) dt = ({a.gamma1:g} x {x_max:g}^2 + {a.gamma2:g}) "
              f"x {dt:g} = {rate * dt:.4g} must be <= 1 (a correction of at most the whole error per tick)")
        c.add("adaptive.rate", _close(a.control_period_s, dt, REL), a.control_period_s, dt,
              f"proving run at dt = {a.control_period_s:g} s, the rig's force loop runs at 1/force_hz = {dt:g} s")
    noise = plant.sensors.force_noise_n
    gate_ok = 3.0 * noise <= a.contact_gate_n < a.desired_force_n
    c.add("adaptive.contact_gate", gate_ok, a.contact_gate_n, [3.0 * noise, a.desired_force_n],
          f"contact gate {a.contact_gate_n:g} N must lie in [3 x force noise {noise:g} N, f_r = {a.desired_force_n:g} N)")
    noise_ok = (a.force_noise_n >= noise * (1 - REL)
                and a.position_noise_m >= plant.sensors.lvdt_noise_m * (1 - REL))
    c.add("adaptive.noise", noise_ok, [a.force_noise_n, a.position_noise_m],
          [noise, plant.sensors.lvdt_noise_m],
          f"proving run with force noise {a.force_noise_n:g} N and position noise {a.position_noise_m:g} m; "
          f"the plant's [sensors]: {noise:g} N, LVDT {plant.sensors.lvdt_noise_m:g} m")
    imp = gf.impedance
    if imp is not None:
        same = (_close(a.impedance_m_d, imp.mass[0], REL) and _close(a.impedance_b_d, imp.damping[0], REL)
                and _close(a.impedance_k_d, imp.stiffness[0], REL))
        c.add("adaptive.impedance", same, [a.impedance_m_d, a.impedance_b_d, a.impedance_k_d],
              [imp.mass[0], imp.damping[0], imp.stiffness[0]],
              "simulated with the x-axis impedance of [impedance]" if same else
              "simulated with an impedance other than [impedance]'s x axis: rerun simulate-adaptive --write")
    _resimulate(gf, c)
    c.add("adaptive.lyapunov", a.lyapunov_final <= a.lyapunov_initial, a.lyapunov_final, a.lyapunov_initial,
          f"V(end) = {a.lyapunov_final:.4g} must not exceed V(0) = {a.lyapunov_initial:.4g}")
    settled = abs(a.final_force_n - a.desired_force_n) <= 0.01 * a.desired_force_n and a.settling_time_s <= a.duration_s
    c.add("adaptive.settled", settled, a.final_force_n, a.desired_force_n,
          f"final force {a.final_force_n:.5g} N within 1 % of f_r = {a.desired_force_n:g} N, settled at "
          f"{a.settling_time_s:.4g} s of {a.duration_s:g} s")


_TICKS_MAX = 200_000
"""Longest proving run check-gains re-simulates [ticks] (the shipped one has 500)."""


def _resimulate(gf: GainFile, c: Checks) -> None:
    """Re-run the proving simulation (``adaptive.scenario``, ``.resimulated``, ``.physics``)."""
    from ..design.single_axis.adaptive_job import SCENARIOS, force_metrics, physics_failures, rerun_proving_simulation

    a, h = gf.adaptive, gf.hydraulic
    known = SCENARIOS.get(a.scenario)
    problems = []
    if a.servo != "hydraulic":
        problems.append(f"servo {a.servo!r} (the runtime runs the three-state servo: prove with 'hydraulic')")
    if h is None:
        problems.append("no [hydraulic] section to take the servo from")
    if known is None or known.stiffness_step_factor != 1.0 or known.port_amplitude_m != 0.0:
        problems.append(f"scenario {a.scenario!r} (the proof re-runs a static port: 'paper')")
    ticks = a.duration_s / a.control_period_s
    if not ticks <= _TICKS_MAX:
        problems.append(f"{ticks:.3g} ticks (at most {_TICKS_MAX} are re-simulated)")
    c.add("adaptive.scenario", not problems, a.scenario, "paper, hydraulic servo",
          "a static-port run with the hydraulic servo, which check-gains re-simulates" if not problems else
          "cannot re-simulate the proof: " + "; ".join(problems))
    if problems:
        return
    from ..design.impedance.stability import ServoTF

    servo = ServoTF.three_state(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af)
    run = rerun_proving_simulation(a, servo)
    failures = physics_failures(run, force_limit_n=(gf.limits or gf.plant.limits).contact_force_limit_n)
    c.add("adaptive.physics", not failures, len(failures), 0,
          "; ".join(failures) if failures else "the re-simulated run stays finite, in contact once made, and "
                                               "below the contact force limit")
    m = force_metrics(run)
    v = run["lyapunov"]
    settle = m.settling_time_s if m.settling_time_s is not None else math.inf
    c.evidence("adaptive.resimulated", [("final_force_n", a.final_force_n, m.final_force_n),
                                        ("settling_time_s", a.settling_time_s, settle),
                                        ("lyapunov_initial", a.lyapunov_initial, float(v[0])),
                                        ("lyapunov_final", a.lyapunov_final, float(v[-1]))], REL_EVIDENCE, 1e-9)
