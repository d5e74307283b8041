"""The place-poles job: from a plant and a requested omega_nc to a design, its PID baseline,
the rig's feasible range and a stable JSON document. The CLI is a thin layer over this."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ...core.table import format_table, num
from ...core.errors import ParameterError
from ...plant.file import LoadedPlant
from .pid import PidDesign, ziegler_nichols_pid
from ...laws.hydraulic.servo import CylinderModel, ServoModel
from .flow_gain import placed_servo_model
from .three_state import RigLimits, ThreeStateDesign, max_feasible_omega_nc, place_three_state
from ..coupled.workspace import prove_workspace


COUPLED_STRATEGIES = {
    "leg-space-mass": "decoupled through M_l(q)",
    "none": "worst modal mass",
}
"""How the design meets the coupled platform (``[design] decoupling``).

- ``leg-space-mass`` (the shipped rig): the runtime decouples the legs through the leg-space
  mass, u = l'/k_sh + D(q)(v - l'/k_sh) with D = omega_h^2 K_h(q)^-1 M_l(q)
  (``dynamics.decoupling``), so every leg sees the per-leg design mass ``cylinder.load_mass_kg``
  and the per-leg design holds on the platform up to what the linearisation drops (geometric
  stiffness, gravity's operating point, the valve, sampling), which the coupled proof keeps.
  Why: the modal masses span more than a decade at every pose, so one gain set for one mass
  cannot be fast on all of them (the best undecoupled one is 22 rad/s) and gain scheduling with
  the pose does not help (the spread is within a pose).
- ``none``: one shared gain set placed for ``load_mass_kg`` and ``design.omega_nc_ratio``;
  ``dynamics.design_search`` finds the pair with the widest omega_nc that keeps
  ``workspace.min_coupled_damping`` (``umbilical-design workspace --search-design``)."""
COUPLED_STRATEGY = COUPLED_STRATEGIES["none"]

REQUEST_RATIO_RANGE = (1e-9, 1e9)
"""omega_nc / omega_h a request may ask for (far wider than any rig delivers: the rig's limits
refuse with numbers inside it)."""


@dataclass(frozen=True)
class OmegaRequest:
    """How omega_nc was asked for: exactly one of rad/s, Hz or a ratio of omega_h."""

    rad_s: float | None = None
    hz: float | None = None
    ratio: float | None = None

    def resolve(self, servo: ServoModel, default_ratio: float) -> float:
        given = [(n, v) for n, v in (("--omega-nc-rad-s", self.rad_s), ("--omega-nc-hz", self.hz),
                                     ("--omega-nc-ratio", self.ratio)) if v is not None]
        if len(given) > 1:
            raise ParameterError(given[1][0], given[1][1], f"give only one of them ({given[0][0]} is given too)")
        for name, v in given:
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(name, v, "must be a finite number > 0")
        w = (self.rad_s if self.rad_s is not None else 2.0 * math.pi * self.hz if self.hz is not None
             else (self.ratio if self.ratio is not None else default_ratio) * servo.omega_h_rad_s)
        lo, hi = REQUEST_RATIO_RANGE
        if given and not lo <= w / servo.omega_h_rad_s <= hi:    # beyond: the gains (omega_nc^3) under/overflow
            name, v = given[0]
            raise ParameterError(name, v, f"must put omega_nc within {lo:g} to {hi:g} x omega_h = "
                                          f"{servo.omega_h_rad_s:.5g} rad/s")
        return w


@dataclass(frozen=True)
class PlacePolesResult:
    """Everything place-poles found."""

    loaded: LoadedPlant
    design: ThreeStateDesign
    pid: PidDesign
    limits: RigLimits
    omega_nc_max_rad_s: float
    omega_nc_limit: str
    coupled: Any = None          # dynamics.workspace.WorkspaceResult: the gains on the coupled platform
    decoupling: str = "none"     # [design] decoupling: the runtime's leg law the proof ran
    decoupling_peak: float = 1.0  # largest |D_ij| over the workspace grid (1 without decoupling)

    @property
    def coupled_peak_command_v(self) -> float:
        """Peak valve command of the reference step on one leg, through D: peak v x max |D_ij|."""
        return self.design.peak_command_v * self.decoupling_peak

    @property
    def feasible(self) -> bool:
        return not self.design.violations

    def to_json(self) -> dict[str, Any]:
        """The stable ``--json`` document (SI units; keys named with them)."""
        d, p, s = self.design, self.pid, self.design.servo

        def pairs(poles) -> list[list[float]]:
            return [[float(z.real), float(z.imag)] for z in poles]

        return {
            "plant": {"rig": self.loaded.plant.rig, "source": self.loaded.source,
                      "sha256": self.loaded.sha256},
            "cylinder_model": s.cylinder_model,
            "compensated": s.compensated,
            "omega_h_rad_s": s.omega_h_rad_s,
            "zeta_h": s.zeta_h,
            "k_sh": s.k_sh,
            "omega_nc_rad_s": d.omega_nc_rad_s,
            "gains": {"k_df": d.k_df, "k_vf": d.k_vf, "k_af": d.k_af},
            "requested_poles": pairs(d.requested_poles),
            "poles": pairs(d.poles),
            "routh_stable": d.routh_stable,
            "bandwidth_rad_s": d.bandwidth_rad_s,
            "overshoot_pct": d.overshoot_pct,
            "rise_time_s": d.rise_time_s,
            "settling_time_s": d.settling_time_s,
            "reference_step_m": d.reference_step_m,
            "peak_command_v": d.peak_command_v,
            "input_max_v": self.limits.input_max_v,
            "valve_loop": {"poles": pairs(d.valve_loop_poles),
                           "min_damping": d.valve_loop_min_damping,
                           "required_min_damping": self.limits.min_valve_loop_damping},
            "omega_nc_max_rad_s": self.omega_nc_max_rad_s,
            "omega_nc_limit": self.omega_nc_limit,
            "feasible": self.feasible,
            "notes": list(d.notes),
            "violations": list(d.violations),
            "coupled": self._coupled_json(),
            "pid": {"rule": p.rule, "kp": p.kp, "ki": p.ki, "kd": p.kd, "tf_s": p.tf_s,
                    "stable": p.stable, "bandwidth_rad_s": p.bandwidth_rad_s,
                    "overshoot_pct": p.overshoot_pct, "rise_time_s": p.rise_time_s,
                    "settling_time_s": p.settling_time_s},
        }

    def _coupled_json(self) -> dict[str, Any] | None:
        w = self.coupled
        if w is None:
            return None
        lo, hi = w.modal_mass_range_kg()
        return {"strategy": COUPLED_STRATEGIES[self.decoupling], "decoupling": self.decoupling,
                "max_decoupling_entry": self.decoupling_peak, "peak_valve_command_v": self.coupled_peak_command_v,
                "poses": len(w.records), "min_least_damping": w.min_least_damping,
                "required_min_damping": w.required_min_damping, "worst_pose": w.worst.pose.tolist(),
                "worst_pole_rad_s": [w.worst.damping_pole.real, w.worst.damping_pole.imag],
                "sampled_with_observer": w.sampled,
                "modal_mass_range_kg": [lo, hi], "design_mass_kg": self.loaded.plant.cylinder.load_mass_kg,
                "reachable": w.reachable, "ok": w.ok}

    def coupled_lines(self) -> list[str]:
        w = self.coupled
        if w is None:
            return []
        lo, hi = w.modal_mass_range_kg()
        p = w.worst.damping_pole
        verdict = "holds" if w.ok else "NOT PROVEN: the coupled platform is " + (
            "unstable" if w.min_least_damping < 0 else "under-damped" if w.min_least_damping < w.required_min_damping
            else "out of reach" if not w.reachable else
            f"too slow (a pole decays at {w.min_decay_rate_rad_s:.3g} rad/s, {w.required_min_decay_rate_rad_s:.3g} rad/s "
            f"required)")
        lines = [f"coupled      {COUPLED_STRATEGIES[self.decoupling]}: gains placed for m_l = "
                 f"{self.loaded.plant.cylinder.load_mass_kg:g} kg; modal masses over the {len(w.records)} workspace "
                 f"poses {lo:.0f}-{hi:.0f} kg"]
        if self.decoupling != "none":
            lines.append(f"             D(q) = omega_h^2 K_h^-1 M_l: largest entry {self.decoupling_peak:.3g}; a "
                         f"{self.design.reference_step_m * 1e3:g} mm step on one leg commands up to "
                         f"{self.coupled_peak_command_v:.3g} V (range +-{self.limits.input_max_v:g} V)")
        return lines + [
            f"             least damping {w.min_least_damping:.4g} (pole {p.real:.4g}{p.imag:+.4g}j rad/s) against "
            f"{w.required_min_damping:g} required: {verdict} (`umbilical-design workspace` for the maps)"]

    def summary(self) -> str:
        """Human-readable report (engineering units where marked)."""
        d, p, s = self.design, self.pid, self.design.servo
        hz = 1.0 / (2.0 * math.pi)
        lines = [
            f"plant        {self.loaded.plant.rig} ({self.loaded.source})",
            f"servo model  {s.cylinder_model} cylinder, flow compensation {'on' if s.compensated else 'off'}",
            f"             omega_h = {s.omega_h_rad_s:.2f} rad/s ({s.omega_h_rad_s * hz:.2f} Hz), "
            f"zeta_h = {s.zeta_h:.4f}, k_sh = {s.k_sh:.5g} (m/s)/V",
            f"request      omega_nc = {d.omega_nc_rad_s:.5g} rad/s ({d.omega_nc_rad_s * hz:.5g} Hz); "
            f"rig allows up to {self.omega_nc_max_rad_s:.5g} rad/s (limit: {self.omega_nc_limit})",
            f"gains        k_df = {d.k_df:.6g} V/m, k_vf = {d.k_vf:.6g} V/(m/s), k_af = {d.k_af:.6g} V/(m/s^2)",
            "poles        " + ", ".join(f"{z.real:.5g}{z.imag:+.5g}j" for z in d.poles) + " rad/s",
            f"Routh        {'stable' if d.routh_stable else 'UNSTABLE'} (a2, a1, a0 = "
            + ", ".join(f"{c:.5g}" for c in d.characteristic) + ")",
            f"valve loop   least damping {d.valve_loop_min_damping:.3g} (required >= {self.limits.min_valve_loop_damping:g})",
            "",
            *format_table(["", "bandwidth [Hz]", "overshoot [%]", "rise [ms]", "settle [ms]"],
                          [[name, num(x.bandwidth_rad_s * hz), num(x.overshoot_pct), num(x.rise_time_s * 1e3),
                            num(x.settling_time_s * 1e3)] for name, x in (("three-state", d), ("PID (Z-N)", p))]),
            f"PID gains    kp = {p.kp:.5g} V/m, ki = {p.ki:.5g} V/(m s), kd = {p.kd:.5g} V s/m ({p.rule})",
            f"command      peak {d.peak_command_v:.3g} V for a {d.reference_step_m * 1e3:g} mm step "
            f"(range +-{self.limits.input_max_v:g} V)",
        ]
        lines += self.coupled_lines()
        lines += [f"note         {n}" for n in d.notes]
        lines += [f"REFUSED      {v}" for v in d.violations]
        return "\n".join(lines)


def run_place_poles(loaded: LoadedPlant, omega: OmegaRequest, *,
                    cylinder_model: CylinderModel | None = None,
                    compensated: bool | None = None, observer_pole: float | None = None) -> PlacePolesResult:
    """Design three-state gains for ``loaded`` and gather the evidence (the coupled proof with the
    leg observer's pole ``observer_pole``, default the plant's ``[runtime]`` starting value)."""
    plant = loaded.plant
    servo = placed_servo_model(plant, cylinder_model=cylinder_model, compensated=compensated)
    w_nc = omega.resolve(servo, plant.design.omega_nc_ratio)
    limits = RigLimits.from_plant(plant)
    design = place_three_state(servo, omega_nc_rad_s=w_nc, limits=limits)
    pid = ziegler_nichols_pid(servo)
    w_max, why = max_feasible_omega_nc(servo, limits)

    mode = plant.design.decoupling
    coupled = prove_workspace(plant, design.gains, compensated=servo.compensated, decoupling=mode,
                              omega_h_rad_s=servo.omega_h_rad_s, zeta_h=servo.zeta_h, k_sh=servo.k_sh,
                              observer_pole=plant.runtime.observer_pole if observer_pole is None else observer_pole)
    peak = coupled.decoupling_peak_entry
    return PlacePolesResult(loaded=loaded, design=design, pid=pid, limits=limits,
                            omega_nc_max_rad_s=w_max, omega_nc_limit=why, coupled=coupled, decoupling=mode,
                            decoupling_peak=peak)
