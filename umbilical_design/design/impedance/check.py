"""The impedance-check job: the three verdicts of :mod:`.stability` per Cartesian axis over
the environment range, the steady-state force error, and the smallest passing b_d."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from ...plant.file import AXES, Plant
from ...laws.impedance import force_error as fe
from . import servo_contact as sc
from . import stability as st
from ...plant.sections.impedance import AxisImpedance

DENSE_POINTS = 2001      # k_e samples for the closed-form verdicts (exact per sample)
SERVO_POINTS = 9         # k_e samples (log-spaced, both ends) for the hydraulic-servo contact check


@dataclass(frozen=True, kw_only=True)
class AxisSpec(AxisImpedance):
    """What impedance-check checks on one axis (SI units of that axis): THE axis-impedance type
    (:class:`~umbilical_design.plant.sections.impedance.AxisImpedance`: m_d, b_d, k_d and every per-axis
    field it declares, bounds checked) with the axis's name, its environment range, the desired
    force and the estimate errors of eq. 62."""

    axis: str
    k_e_min: float
    k_e_max: float
    k_e_nominal: float
    b_e: float
    m_e: float
    f_r: float
    dx_e: float
    dk_e: float

    @property
    def impedance(self) -> AxisImpedance:
        """The target impedance alone (the fields of :class:`AxisImpedance`)."""
        return AxisImpedance(**{f.name: getattr(self, f.name) for f in fields(AxisImpedance)})

    def with_impedance(self, **changes: float) -> "AxisSpec":
        """This axis with some of its target impedance's fields (m_d, b_d, k_d, ...) replaced."""
        unknown = set(changes) - {f.name for f in fields(AxisImpedance)}
        if unknown:
            raise TypeError(f"not a target-impedance field: {sorted(unknown)}")
        return replace(self, **changes)

    @property
    def design_key(self) -> tuple:
        """What the verdicts depend on besides the servo (impedance and environment): axes
        with equal keys have equal verdicts, designed and checked once."""
        return (self.impedance, self.k_e_min, self.k_e_max, self.b_e, self.m_e)


@dataclass(frozen=True, kw_only=True)
class AxisVerdict:
    """All verdicts for one axis over its whole environment range."""

    spec: AxisSpec
    zeta_d: float
    bound_min_zeta_d: float
    bound_ok: bool
    frequency_ok: bool
    frequency_margin: float
    frequency_ok_grid: bool
    min_real_part: float
    contact_ok_ideal: bool
    contact_min_ideal: float
    contact_ok_hydraulic: bool | None
    contact_min_hydraulic: float | None
    worst_ke: float
    e_ss: float
    f_ss: float
    failures: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return not self.failures

    def to_json(self) -> dict[str, Any]:
        s = self.spec
        return {
            "axis": s.axis, "m_d": s.m_d, "b_d": s.b_d, "k_d": s.k_d,
            "k_e_range": [s.k_e_min, s.k_e_max], "b_e": s.b_e, "m_e": s.m_e,
            "zeta_d": self.zeta_d, "bound_min_zeta_d": self.bound_min_zeta_d,
            "bound_ok": self.bound_ok, "frequency_ok": self.frequency_ok,
            "frequency_margin": self.frequency_margin, "frequency_ok_grid": self.frequency_ok_grid,
            "min_real_part": self.min_real_part,
            "contact_ok_ideal_servo": self.contact_ok_ideal,
            "contact_min_penetration_ideal": self.contact_min_ideal,
            "contact_ok_hydraulic_servo": self.contact_ok_hydraulic,
            "contact_min_penetration_hydraulic": self.contact_min_hydraulic,
            "worst_ke_n_per_m": self.worst_ke,
            "force_error": {"e_ss_n": self.e_ss, "f_ss_n": self.f_ss, "k_e_n_per_m": s.k_e_nominal,
                            "dx_e_m": s.dx_e, "dk_e_n_per_m": s.dk_e, "f_r_n": s.f_r},
            "ok": self.ok, "failures": list(self.failures),
        }


def _fields_of(a: AxisImpedance) -> dict[str, Any]:
    return {f.name: getattr(a, f.name) for f in fields(AxisImpedance)}


def axes_from_plant(plant: Plant) -> tuple[AxisSpec, ...]:
    """The six axes as the plant file states them."""
    e, i = plant.environment, plant.impedance
    return tuple(AxisSpec(axis=a, **_fields_of(i.axis(n)),
                          k_e_min=e.stiffness_min[n], k_e_max=e.stiffness_max[n],
                          k_e_nominal=e.stiffness_nominal[n], b_e=e.damping[n],
                          m_e=e.mass[n], f_r=i.desired_force[n],
                          dx_e=i.position_estimate_error[n],
                          dk_e=i.stiffness_estimate_error[n])
                 for n, a in enumerate(AXES))


def axes_from_section(plant: Plant, stored: Any) -> tuple[AxisSpec, ...]:
    """The six axes as a gain file's ``[impedance]`` section (``stored``,
    :class:`~umbilical_design.gainfile.file.ImpedanceSection`) states them: its target impedance,
    proven range and f_r; the plant's nominal k_e and estimate errors."""
    return tuple(replace(spec, **_fields_of(stored.axis(n)), k_e_min=stored.stiffness_min[n],
                         k_e_max=stored.stiffness_max[n], b_e=stored.environment_damping[n],
                         m_e=stored.environment_mass[n], f_r=stored.desired_force[n])
                 for n, spec in enumerate(axes_from_plant(plant)))


def _ke_grid(spec: AxisSpec, n: int) -> np.ndarray:
    if spec.k_e_min == spec.k_e_max:
        return np.array([spec.k_e_min])
    return np.geomspace(spec.k_e_min, spec.k_e_max, n)


def hydraulic_contact(spec: AxisSpec, servo: st.ServoTF, b_d: float | None = None, *,
                      points: int = SERVO_POINTS) -> tuple[float, float]:
    """(worst min penetration ratio, its k_e) over the range through the servo; -inf if unstable.
    Every k_e point is exact (:func:`.servo_contact.contact_margins`, all points at once)."""
    b = spec.b_d if b_d is None else b_d
    ke = _ke_grid(spec, points)
    _, margin = sc.contact_margins(servo, spec.m_d, b, spec.k_d, ke, spec.b_e, spec.m_e)
    i = int(np.argmin(margin))          # the first k_e at the least margin
    return float(margin[i]), float(ke[i])


def check_axis(spec: AxisSpec, servo: st.ServoTF | None, *, check_ideal: bool = True,
               hydraulic: tuple[float, float] | None = None) -> AxisVerdict:
    """Every verdict for one axis over the whole range (``servo`` None: hydraulic not checked;
    ``hydraulic``: :func:`hydraulic_contact` of this spec and servo, already computed).
    Parameters so extreme that double precision overflows give a failure naming the
    non-finite figures, never a numpy warning."""
    with np.errstate(all="ignore"):
        return _check_axis(spec, servo, check_ideal=check_ideal, hydraulic=hydraulic)


def _check_axis(spec: AxisSpec, servo: st.ServoTF | None, *, check_ideal: bool,
                hydraulic: tuple[float, float] | None) -> AxisVerdict:
    ke = _ke_grid(spec, DENSE_POINTS)
    z = float(st.zeta_d(spec.m_d, spec.b_d, spec.k_d))
    # eq. 54: the bound grows with k_e, so its worst case is k_e_max
    bound = float(st.eq54_min_zeta(spec.k_e_max, spec.k_d))
    bound_ok = z >= bound
    fm = st.frequency_margin(spec.m_d, spec.b_d, spec.k_d, ke, spec.b_e, spec.m_e)
    i_f = int(np.argmin(fm))
    # the grid figure min_real_part (informative; the verdict is the exact margin): 51 environments
    _, re = st.real_part_on_grid(spec.m_d, spec.b_d, spec.k_d, ke[:: max(1, (len(ke) - 1) // 50)], spec.b_e, spec.m_e)
    min_re = float(np.min(re))
    cm = st.contact_min_ideal(spec.m_d, spec.b_d, spec.k_d, ke, spec.b_e, spec.m_e)
    i_c = int(np.argmin(cm))
    failures = []
    worst = spec.k_e_max
    if not bound_ok:
        failures.append(f"{spec.axis}: eq. 54 bound fails at k_e = {spec.k_e_max:.6g}: zeta_d = {z:.4g} "
                        f"< (sqrt(1 + k_e/k_d) - 1)/2 = {bound:.4g}")
    if fm[i_f] < 0:
        worst = float(ke[i_f]) if not failures else worst
        failures.append(f"{spec.axis}: frequency-domain condition (eq. 53) fails at k_e = {ke[i_f]:.6g}: "
                        f"min Re{{G_d/(G_d+G_e)}} numerator margin = {fm[i_f]:.4g} < 0")
    contact_ok_ideal = bool(cm[i_c] >= -st.CONTACT_TOLERANCE)
    if check_ideal and not contact_ok_ideal:
        worst = float(ke[i_c]) if not failures else worst
        failures.append(f"{spec.axis}: contact lost with the ideal servo at k_e = {ke[i_c]:.6g}: "
                        f"min penetration = {cm[i_c]:.4g} x the step, limit 0")
    hyd_ok = hyd_min = None
    if servo is not None:
        hyd_min, hyd_ke = hydraulic_contact(spec, servo) if hydraulic is None else hydraulic
        hyd_ok = bool(hyd_min >= -st.CONTACT_TOLERANCE)
        if not hyd_ok:
            worst = hyd_ke if not failures else worst
            what = ("the closed loop is unstable" if hyd_min == -math.inf
                    else f"min penetration = {hyd_min:.4g} x the step, limit 0")
            failures.append(f"{spec.axis}: contact lost with the hydraulic servo at k_e = {hyd_ke:.6g}: {what}")
    if not failures:
        # no failure: report where the margins are thinnest (the eq. 54 worst case)
        worst = spec.k_e_max
    if not spec.k_e_nominal - spec.dk_e > 0:
        raise ParameterError(f"{spec.axis}: stiffness estimate k_e~ = k_e nominal - stiffness_estimate_error",
                             spec.k_e_nominal - spec.dk_e,
                             f"must be > 0 for eq. 63 (k_e nominal = {spec.k_e_nominal:g}, error = {spec.dk_e:g})")
    e_ss = float(fe.error_from_estimates(spec.dx_e, spec.dk_e, spec.k_e_nominal, spec.k_d, spec.f_r))
    figures = {"zeta_d": z, "eq. 54 least zeta_d": bound, "eq. 53 margin": float(fm[i_f]),
               "ideal-servo contact margin": float(cm[i_c]), "e_ss": e_ss}
    if hyd_min is not None and hyd_min != -math.inf:
        figures["hydraulic contact margin"] = hyd_min
    bad = [f"{k} = {v}" for k, v in figures.items() if not math.isfinite(v)]
    if bad:
        failures.append(f"{spec.axis}: non-finite result ({', '.join(bad)}) for m_d = {spec.m_d:g}, b_d = {spec.b_d:g}, "
                        f"k_d = {spec.k_d:g}, k_e = {spec.k_e_min:g}-{spec.k_e_max:g}: the verdicts cannot be trusted")
    return AxisVerdict(
        spec=spec, zeta_d=z, bound_min_zeta_d=bound, bound_ok=bool(bound_ok),
        frequency_ok=bool(fm[i_f] >= 0), frequency_margin=float(fm[i_f]),
        frequency_ok_grid=bool(min_re >= 0), min_real_part=min_re,
        contact_ok_ideal=contact_ok_ideal, contact_min_ideal=float(cm[i_c]),
        contact_ok_hydraulic=hyd_ok, contact_min_hydraulic=hyd_min, worst_ke=worst,
        e_ss=e_ss, f_ss=spec.f_r - e_ss, failures=tuple(failures))


def _bisect_min(ok, lo: float, hi: float, rel: float = 1e-4) -> float:
    """Smallest b in [lo, hi] with ok(b), assuming ok is monotone (hi must pass)."""
    if ok(lo):
        return lo
    while hi - lo > rel * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def smallest_damping(spec: AxisSpec, servo: st.ServoTF | None, *, check_ideal: bool = True) -> float:
    """Smallest b_d passing every verdict over the whole range (bisection; each verdict is
    monotone in b_d). Returns inf if none up to 1e4 x the eq. 54 value passes."""
    ke = _ke_grid(spec, DENSE_POINTS)
    b_bound = float(st.eq54_min_damping(spec.m_d, spec.k_d, spec.k_e_max))
    hi = max(b_bound, 2.0 * math.sqrt(spec.m_d * spec.k_d)) * 2.0

    def freq_ok(b):
        return bool(np.all(st.frequency_margin(spec.m_d, b, spec.k_d, ke, spec.b_e, spec.m_e) >= 0))

    def ideal_ok(b):
        return bool(np.all(st.contact_min_ideal(spec.m_d, b, spec.k_d, ke, spec.b_e, spec.m_e) >= -st.CONTACT_TOLERANCE))

    ke_servo = _ke_grid(spec, SERVO_POINTS)

    def hyd_ok(b):  # the very verdict check_axis gives (same k_e points), so the suggestion passes it
        return bool(np.all(sc.contact_ok(servo, spec.m_d, b, spec.k_d, ke_servo, spec.b_e, spec.m_e)))

    checks = [freq_ok] + ([ideal_ok] if check_ideal else []) + ([hyd_ok] if servo is not None else [])
    lo = b_bound
    for ok in checks:
        top = max(hi, lo)
        while not ok(top):
            top *= 2.0
            if top > 1e4 * max(hi, 1.0):
                return math.inf
        lo = _bisect_min(ok, lo, top)
    return lo


@dataclass(frozen=True)
class ImpedanceCheck:
    """The whole check: one verdict per axis, and what was checked."""

    axes: tuple[AxisVerdict, ...]
    servo_mode: str
    servo_omega_nc_rad_s: float | None
    suggested: bool
    margin: float

    @property
    def ok(self) -> bool:
        return all(a.ok for a in self.axes)

    @property
    def failures(self) -> list[str]:
        return [f for a in self.axes for f in a.failures]

    def to_json(self) -> dict[str, Any]:
        return {"ok": self.ok, "servo": self.servo_mode,
                "servo_omega_nc_rad_s": self.servo_omega_nc_rad_s,
                "suggested": self.suggested, "suggest_margin": self.margin if self.suggested else None,
                "axes": {a.spec.axis: a.to_json() for a in self.axes},
                "failures": self.failures}

    def summary(self) -> str:
        lines = [f"servo for the contact check: {self.servo_mode}"
                 + (f" (three-state, omega_nc = {self.servo_omega_nc_rad_s:.4g} rad/s)"
                    if self.servo_omega_nc_rad_s else "")]

        def yn(v):
            return "-" if v is None else ("ok" if v else "FAIL")

        rows = [[a.spec.axis, num(a.spec.m_d), num(a.spec.b_d, 5), num(a.spec.k_d, 5), num(a.zeta_d),
                 num(a.bound_min_zeta_d), f"{num(a.spec.k_e_min, 3)}-{num(a.spec.k_e_max, 3)}",
                 yn(a.bound_ok), yn(a.frequency_ok), yn(a.contact_ok_ideal), yn(a.contact_ok_hydraulic),
                 num(a.e_ss, 3)] for a in self.axes]
        lines += format_table(["axis", "m_d", "b_d", "k_d", "zeta_d", "eq54 min", "k_e range", "eq54", "eq53",
                               "ideal", "hydr.", "e_ss"], rows)
        lines.append("units: x, y, z in kg, N s/m, N/m, N; roll, pitch, yaw in kg m^2, N m s/rad, N m/rad, N m. "
                     "e_ss: eq. 63 at the nominal k_e with the stated estimate errors")
        if self.suggested:
            lines.append(f"b_d suggested: (1 + {self.margin:g}) x the smallest b_d passing every verdict over the range")
        lines += [f"FAIL  {f}" for f in self.failures]
        return "\n".join(lines)


def run_impedance_check(axes: tuple[AxisSpec, ...], *, servo: st.ServoTF | None,
                        servo_mode: str, servo_omega_nc_rad_s: float | None, suggest: bool,
                        margin: float) -> ImpedanceCheck:
    """Check (and with ``suggest`` first choose b_d for) every axis."""
    check_ideal = servo_mode in ("ideal", "both")
    hyd = servo if servo_mode in ("hydraulic", "both") else None
    with np.errstate(all="ignore"):       # overflow shows as non-finite figures, named in check_axis
        return _run(axes, hyd, servo_mode=servo_mode, servo_omega_nc_rad_s=servo_omega_nc_rad_s,
                    suggest=suggest, margin=margin, check_ideal=check_ideal)


def _run(axes, hyd, *, servo_mode, servo_omega_nc_rad_s, suggest, margin, check_ideal) -> ImpedanceCheck:
    out = []
    chosen: dict[tuple, float] = {}       # identical axes (x, y, z on the shipped rig) are designed once
    contact: dict[tuple, tuple[float, float]] = {}
    for spec in axes:
        key = spec.design_key
        if suggest:
            if key not in chosen:
                chosen[key] = smallest_damping(spec, hyd, check_ideal=check_ideal)
            if math.isfinite(chosen[key]):
                spec = replace(spec, b_d=(1.0 + margin) * chosen[key])
        ckey = spec.design_key
        if hyd is not None and ckey not in contact:
            contact[ckey] = hydraulic_contact(spec, hyd)
        out.append(check_axis(spec, hyd, check_ideal=check_ideal, hydraulic=contact.get(ckey)))
    return ImpedanceCheck(axes=tuple(out), servo_mode=servo_mode,
                          servo_omega_nc_rad_s=servo_omega_nc_rad_s if hyd is not None else None,
                          suggested=suggest, margin=margin)


def distinct_axes(verdicts) -> list[tuple[AxisSpec, tuple[str, ...]]]:
    """(spec, names of the later axes identical to it) for each distinct impedance and
    environment among ``verdicts`` (AxisVerdict), in axis order: one stability map each."""
    groups: dict[tuple, list] = {}
    for v in verdicts:
        s = v.spec
        groups.setdefault(s.design_key, []).append(s)
    return [(g[0], tuple(s.axis for s in g[1:])) for g in groups.values()]


def hydraulic_servo(plant: Plant, hydraulic: Any | None) -> tuple[st.ServoTF, float, str]:
    """The three-state closed loop to put inside the impedance loop: from a gain file's
    [hydraulic] section when given, else the plant's default place-poles design.

    Raises
    ------
    DesignError
        When the plant's default design is one the rig cannot deliver.
    """
    if hydraulic is not None:
        h = hydraulic
        return (st.ServoTF.three_state(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af),
                h.omega_nc_rad_s, "gain file [hydraulic]")
    servo = placed_servo_model(plant)
    d = design_from_plant(plant, servo, plant.design.omega_nc_ratio * servo.omega_h_rad_s)
    if d.violations:
        raise DesignError("the plant's default three-state design is refused, so the hydraulic "
                          "servo cannot be checked: " + "; ".join(d.violations))
    return st.ServoTF.three_state(servo.omega_h_rad_s, servo.zeta_h, servo.k_sh, *d.gains), \
        d.omega_nc_rad_s, "plant default place-poles design"


from .stability_map import StabilityMap, stability_map  # noqa: E402,F401 - the map's home; kept importable here
from ...core.errors import ParameterError
from ...core.errors import DesignError
from ..servo.flow_gain import placed_servo_model
from ..servo.three_state import design_from_plant
from ...core.table import format_table, num

__all__ = ["AxisImpedance", "AxisSpec", "AxisVerdict", "ImpedanceCheck", "axes_from_plant", "axes_from_section", "check_axis",
           "distinct_axes", "hydraulic_contact", "hydraulic_servo", "run_impedance_check", "smallest_damping"]
