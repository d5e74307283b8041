"""Every check-gains criterion as a person reads it: its label, the SI unit of its value and
limit, the display unit, which way the limit holds, and where the paper (or, where the paper
is silent, this tool) states it (:data:`CRITERIA`, keyed by the check's name).

The console (``check-gains``, ``design``) and the sign-off report format a check through
:func:`check_text` and :func:`check_line`, so the two agree. The verdicts are never re-judged
here: a row shows the :class:`Check` the gate computed. A check this table does not know is
shown with its value and limit as stored (SI), and its unit "—".
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from ..core.criteria import CriterionSpec, CriterionText, criterion_line, describe

__all__ = ["CRITERIA", "CriterionRow", "CriterionSpec", "check_line", "check_text", "criterion_rows", "spec_of"]

_S = CriterionSpec
CRITERIA: dict[str, CriterionSpec] = {
    "sections.complete": _S("every design section present", "", "==", "tool"),
    "provenance.plant_sha256": _S("plant file's SHA-256 = the one designed from", "", "==", "tool"),
    "provenance.plant_contents": _S("plant file = the gain file's [plant] copy", "", "==", "tool"),
    "provenance.plant_defaults": _S("plant keys left to their defaults = the ones recorded", "", "==", "tool"),
    "hydraulic.model": _S("servo model ω_h, ζ_h, k_sh re-derived", "", "==", "eqs. 17-26"),
    "hydraulic.gains": _S("k_df, k_vf, k_af re-derived from ω_nc", "", "==", "eq. 43 (corrected)"),
    "hydraulic.routh": _S("Routh-Hurwitz a2 a1 − a0 > 0", "1", ">", "eq. 40 (completed)"),
    "hydraulic.routh_evidence": _S("stored Routh verdict", "", "==", "eq. 40"),
    "hydraulic.poles": _S("closed-loop poles = eig(A − B K) [rad/s: re, im]", "", "==", "eq. 42"),
    "hydraulic.valve_bandwidth": _S("ω_nc below the valve's bandwidth fraction", "rad/s", "<=", "§3.3"),
    "hydraulic.valve_loop_damping": _S("least damping with the valve's dynamics", "1", ">=", "§3.3"),
    "hydraulic.command_range": _S("peak valve command of the reference step", "V", "<=", "§3.3"),
    "hydraulic.evidence": _S("bandwidth, overshoot, rise, settling re-derived", "", "==", "eqs. 41-42"),
    "hydraulic.decoupling": _S("leg law = the plant's", "", "==", "eq. 14"),
    "hydraulic.compensation": _S("compensation settings = the plant's", "", "==", "eqs. 22-24"),
    "hydraulic.compensation_deadband": _S("compensation deadband in range", "V", "in", "eqs. 22-24"),
    "impedance.range": _S("proven stiffness range covers the plant's", "", "==", "eq. 54"),
    "impedance.desired_force": _S("f_r per axis = the plant's", "N", "==", "§4.3"),
    "impedance.servo": _S("proven with the [hydraulic] servo (ω_nc)", "rad/s", "==", "§4.2"),
    "impedance.eq54": _S("ζ_d against the eq. 54 bound", "1", ">=", "eq. 54"),
    "impedance.frequency": _S("exact frequency-domain margin", "1", ">=", "eq. 53"),
    "impedance.contact_ideal": _S("least penetration, ideal servo (× step)", "1", ">=", "eq. 52"),
    "impedance.contact_hydraulic": _S("least penetration, hydraulic servo (× step)", "1", ">=", "eq. 52"),
    "impedance.evidence": _S("stored verdicts re-derived", "", "==", "eqs. 52-54"),
    "following.match_plant": _S("port motion and limits = the plant's", "", "==", "§5.2"),
    "following.criteria": _S("what each axis was designed for", "", "==", "§5.2"),
    "following.verdict": _S("following lag, force to follow", ("m", "N"), "<=", "eq. 45, §5.2"),
    "following.budget": _S("following's force budget within the contact-force limit", "N", "<=", "§5.2"),
    "following.evidence": _S("stored following figures re-derived", "", "==", "eq. 45"),
    "adaptive.bounds": _S("k̃_e bounds contain the environment range", "N/m", "==", "eq. 73"),
    "adaptive.initial_estimate": _S("k̃_e(0) inside the range", "N/m", "in", "eq. 73"),
    "adaptive.desired_force": _S("f_r = the impedance's", "N", "==", "eq. 64"),
    "adaptive.discrete_stability": _S("estimator period against its stability bound", "s", "<=", "eq. 73", display="ms"),
    "adaptive.step_gain": _S("per-tick estimator gain", "1", "<=", "eqs. 75-77"),
    "adaptive.rate": _S("proving run at the force-loop period", "s", "==", "§4.6"),
    "adaptive.contact_gate": _S("contact gate between 3σ noise and f_r", "N", "in", "eq. 73"),
    "adaptive.noise": _S("proving run's noise ≥ the sensors'", ("N", "m"), "==", "tool"),
    "adaptive.impedance": _S("simulated with [impedance]'s x axis", "", "==", "eq. 57"),
    "adaptive.scenario": _S("the re-simulated scenario", "", "==", "§4.5"),
    "adaptive.physics": _S("re-simulated run finite, in contact, under the limit", "", "==", "§4.5"),
    "adaptive.resimulated": _S("stored run figures re-derived", "", "==", "eqs. 79-82"),
    "adaptive.lyapunov": _S("V(end) ≤ V(0)", "1", "<=", "eq. 73"),
    "adaptive.settled": _S("final force within 1 % of f_r", "N", "==", "§4.5"),
    "limits.force_above_fr": _S("contact-force limit above f_r", "N", ">", "§5.3"),
    "limits.approach_speed": _S("approach speed within v_max", "m/s", "<=", "Table 1"),
    "limits.tracking_thresholds": _S("7 mm ≤ 10 mm < 150 mm", "m", "<", "§5.3"),
    "limits.lateral_capacity": _S("legs' lateral acceleration with the load pressures within p_s", "m/s^2", ">", "eq. 14"),
    "limits.tracking_accel": _S("lag of a reversing y, z reference", "m", "<=", "§5.3"),
    "limits.tracking_accel_plate": _S("plate's inertial reading left at the approach's acceleration", "N", "<", "Fig. 19c"),
    "limits.stroke_margin": _S("stroke margin inside (0, half stroke)", "m", "in", "Table 1"),
    "limits.force_reachable": _S("contact-force limit below one leg's stall force", "N", "<", "Table 1"),
    "limits.vision_timeout": _S("vision timeout between one frame and the blind reach", "s", "in", "§4.6"),
    "limits.match_plant": _S("[limits] = the plant's", "", "==", "tool"),
    "rates.order": _S("servo ≥ force ≥ vision rate", "Hz", "==", "§4.6"),
    "rates.servo_vs_bandwidth": _S("servo rate ≥ 10 × closed-loop bandwidth", "Hz", ">=", "§4.6"),
    "rates.match_plant": _S("[rates] = the plant's", "", "==", "tool"),
    "runtime.match_plant": _S("[runtime] = the plant's", "", "==", "tool"),
    "runtime.force_timeout": _S("force timeout ≥ one force period", "s", ">=", "§4.6", display="ms"),
    "runtime.clock_tolerance": _S("clock tolerance below one servo period", "s", "<", "§4.6", display="ms"),
    "runtime.reference_speed": _S("reference rate limit ≥ the approach speed", "m/s", ">=", "tool"),
    "runtime.reference_outpaces_port": _S("reference outpaces §5.2's port", "m/s", ">=", "§5.2"),
    "runtime.port_speed": _S("port-speed limit admits §5.2's tracking", "m/s", ">=", "§5.2"),
    "runtime.retract": _S("safe-stop retract inside the stroke", "m", "", "tool"),
    "runtime.retract_clears_pin": _S("safe-stop retract clears the guide pin", "m", ">=", "tool"),
    "runtime.port_speed_window": _S("port-speed window", "s", "==", "tool"),
    "runtime.relative_speed_screen": _S("relative-speed screen's false stops per frame on vision noise", "1", "<=", "§4.6"),
    "runtime.contact_window": _S("contact gate armed before contact", "m", ">", "tool"),
    "runtime.sampled_loop": _S("spectral radius of the sampled loop with observer", "1", "<", "tool"),
    "runtime.contact_gate": _S("approach's contact gate below f_r", "N", "<", "tool"),
    "kinematics.home": _S("condition number of ∂l/∂q at home", "1", "<", "eqs. 11-13"),
    "undock.relaxed_force": _S("force on the latch when it opens", "N", "<=", "tool"),
    "undock.release_strike": _S("pin strike force on release", "N", "<=", "tool"),
    "undock.withdraw_speed": _S("withdraw speed within the limits", "m/s", "<=", "tool"),
    "undock.relaxed_hold": _S("relaxed hold ≥ two force periods", "s", ">=", "tool"),
    "undock.relax_corner": _S("relax corner below the latched resonance", "rad/s", "<", "tool"),
    "undock.relaxes_between_reversals": _S("relaxed between port reversals", "s", "<=", "tool"),
    "undock.relax_timeout": _S("relax timeout ≥ reversal + decay + hold", "s", ">=", "tool"),
    "undock.latch_open_timeout": _S("latch-open timeout ≥ two servo ticks", "s", ">=", "tool"),
    "docking.proven": _S("docking proof present", "", "==", "§5.3"),
    "docking.inputs": _S("docking result bound to this plant and sections", "", "==", "§5.3"),
    "docking.seal": _S("docking figures sealed", "", "==", "§5.3"),
    "docking.criteria": _S("stored docking figures meet the limits", "", "==", "§5.3, Figs. 19-20"),
    "docking.scenario": _S("scenario is this tool's", "", "==", "§5.3"),
    "docking.sensors": _S("sensors simulated are the plant's", "", "==", "§5.3"),
    "docking.rerun": _S("docking re-run reproduces the stored result", "", "==", "§5.3"),
    "docking.inserting": _S("docking proof's criteria", "", "==", "§5.3"),
    "certificate.inputs": _S("certificate bound to this plant and sections", "", "==", "tool"),
    "certificate.dispersions": _S("certificate sampled the dispersion file given", "", "==", "tool"),
    "certificate.seal": _S("certificate figures sealed", "", "==", "tool"),
    "certificate.bounds": _S("stored bounds follow from the stored counts", "", "==", "tool"),
    "certificate.verdict": _S("every failure-probability bound within its target", "", "==", "tool"),
    "certificate.rerun": _S("certificate re-run reproduces the stored one", "", "==", "tool"),
    "workspace.mission": _S("box's difference from the mission's, in half-resolutions", "1", "<=", "§5.2, §5.3"),
    "coupled.reach": _S("least stroke margin over the workspace", "m", ">=", "eqs. 11-13"),
    "coupled.damping": _S("least damping of the coupled loop (sampled)", "1", ">=", "eq. 14"),
    "coupled.decay_rate": _S("slowest pole's decay rate -Re(s) of the coupled loop", "rad/s", ">=", "eq. 14",
                          display="rad/s"),
    "coupled.held_decoupling": _S("least damping with D(q) held between refreshes (sampled)", "1", ">=", "eq. 14"),
    "coupled.command_range": _S("peak valve command through the leg law", "V", "<=", "eq. 14"),
    "coupled.command_noise": _S("valve noise per metre RMS of LVDT noise", "V/m", "", "eq. 14"),
    "coupled.gravity_load": _S("gravity load |p_L|/p_s", "1", "<", "eqs. 22-24"),
    "coupled.flow_gain": _S("least damping with the single-rod flow gain", "1", ">=", "eq. 19 (single-rod)"),
    "coupled.plate_noise": _S("plate residual from LVDT noise: gate, limit", ("N", "N"), "<=", "Fig. 19c"),
    "coupled.compensation_deadband": _S("deadband = 3σ of the noise's command", "V", "==", "eqs. 22-24"),
    "coupled.plate_loop": _S("force loop around the plate residual", "1", ">=", "Fig. 19c"),
    "verification": _S("the recomputation completed", "", "==", "tool"),
}
"""check name (without its [axis] suffix) -> what it is."""

_AXIS = re.compile(r"^(?P<base>[^\[]+)(\[(?P<axis>[a-z]+)\])?$")


def spec_of(name: str) -> tuple[CriterionSpec, str | None]:
    """The spec of a check name and its axis (``impedance.eq54[x]`` -> eq54's spec, "x")."""
    m = _AXIS.match(name)
    base, axis = (m.group("base"), m.group("axis")) if m else (name, None)
    spec = CRITERIA.get(base)
    if spec is None:
        return CriterionSpec(label=base, unit="—", sense="", ref="—"), axis
    return spec, axis


def check_text(c: Any) -> CriterionText:
    """The strings of one ``verify.Check`` (value, limit, margin in display units)."""
    spec, axis = spec_of(c.name)
    return describe(spec, c.ok, c.value, c.limit, axis=axis)


def check_line(c: Any, *, message: bool | None = None) -> str:
    """One console line of a check: its name, label, value, limit and margin; a statement's
    line says its message. ``message`` (default: when it fails): the message after a
    numeric line too."""
    t = check_text(c)
    say = (not c.ok) if message is None else message
    return criterion_line(t, name=c.name, detail=str(c.message) if (say or not t.numeric) else None)


@dataclass(frozen=True)
class CriterionRow:
    """One table row of the report: strings a person reads, and the check's own verdict."""

    name: str
    section: str
    label: str
    value: str
    limit: str
    margin: str
    ok: bool
    ref: str
    message: str


def criterion_rows(checks: Any) -> list[CriterionRow]:
    """One row per check (``verify.Check`` objects, in the gate's order), engineering units."""
    rows = []
    for c in checks:
        spec, _ = spec_of(c.name)
        t = check_text(c)
        rows.append(CriterionRow(name=c.name, section=c.name.split(".")[0].split("[")[0], label=t.label,
                                 value=t.value, limit=t.limit, margin=t.margin, ok=bool(c.ok), ref=spec.ref,
                                 message=str(c.message)))
    return rows
