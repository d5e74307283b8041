"""The six leg servos of the runtime (paper §3, Fig. 17's inner loop), at the servo rate:

1. the leg-state observer's prediction (``hydraulic.observer.observer_predict``) and the LVDT
   glitch gate on it (a reading further than ``[runtime] lvdt_innovation_max_m`` from its
   prediction is replaced by the prediction; ``sensor_fault_ticks`` running is a fault);
2. the correction with the LVDT (``observer_correct``), the three-state command saturated to the
   valve's range (``hydraulic.command.three_state_commands``, eq. 36); with ``[hydraulic]
   decoupling = "leg-space-mass"`` that command is the virtual v and the valves get
   u = sat(l'/k_sh + D(q) (v - l'/k_sh)) (``dynamics.decoupling``; the observer is driven by v,
   or by the v a saturated u corresponds to); then -- where chamber
   pressures are fitted -- the flow compensation h(p_L) (``hydraulic.valve.FlowCompensation``,
   eqs. 22-23 with the ``[hydraulic]`` guard and deadband);
3. the jam detector (``hydraulic.jam``): a leg whose averaged innovation departs from what its
   command explains beyond the LVDT noise's false-alarm bound and the flow tolerance is a
   jammed valve, a fault within tens of milliseconds;
4. the watchdog: the fraction of ticks with a valve saturated, and with a leg further than
   ``[runtime] leg_error_max_m`` from its reference, each averaged over ``[runtime] watchdog_s``
   (first order, that time constant); either above ``[runtime] watchdog_duty_max`` is a fault
   (the loop is not doing what check-gains proved: an unstable loop limit-cycles in and out of
   saturation, so a count "without a break" would not see it).
"""

from __future__ import annotations

import math
import struct
from dataclasses import fields
from typing import NamedTuple

import numpy as np

from ..core.ops import NUMPY_OPS
from ..laws.platform.decoupling import LegSpaceDecoupling, decoupled_commands, observer_inputs
from ..laws.platform.decoupling_refresh import body_mass_entries, cylinder_stiffness, decoupling_of
from ..laws.hydraulic.command import ThreeStateGains, three_state_commands
from ..laws.hydraulic.jam import JamDetector, JamSettings
from ..laws.hydraulic.observer import ObserverCoefficients, observer_correct, observer_predict
from ..laws.hydraulic.valve import FlowCompensation
from ..core.statefields import delegate
from .state_parts import DecouplingState, LegServoState

__all__ = ["ConfiguredDecoupling", "LegServoSettings", "LegServos"]

_pack36, _pack6 = struct.Struct("36d").pack_into, struct.Struct("6d").pack_into   # floats into a C-ordered float64 array
_NO_GLITCHES = (0, 0, 0, 0, 0, 0)
DIVERGENCE_EVERY = 5   # servo ticks between the divergence watchdog's samples (a cost, not a tuning:
                       # the average's time constant is [runtime] watchdog_s either way)


@delegate("rows", "inv_rows", "pose_at")
class ConfiguredDecoupling(LegSpaceDecoupling):
    """D(q) (``dynamics.decoupling``) on the runtime's config: K_i(q) = beta_e (A1^2/V1 + A2^2/V2)
    (the single-rod cylinder) from the config's bulk modulus, areas and volumes -- the one route
    by which beta_e reaches the tick -- and M(q) from a
    :class:`~umbilical_design.laws.platform.rigid_body.PlatformDynamics` built from the config.

    Parameters
    ----------
    cfg
        The :class:`~.config.RuntimeConfig`.
    dynamics
        The platform's M(q) and J(q).
    state
        The :class:`~.state_parts.DecouplingState` D, D^-1 and their pose live in (default: its own).
    """

    SCRATCH = ("_j", "_m", "_k", "_lengths")   # the refresh's J(q), M(q), K_h(q), l(q): rewritten first at each

    def __init__(self, cfg, dynamics, state: DecouplingState | None = None) -> None:
        self.state = DecouplingState() if state is None else state
        super().__init__(None, omega_nom_rad_s=cfg.omega_h_rad_s, k_sh=cfg.k_sh, dynamics=dynamics)
        self._cylinder = (cfg.bulk_modulus_pa, cfg.cap_area_m2, cfg.rod_side_area_m2, cfg.dead_volume_cap_m3,
                          cfg.dead_volume_rod_m3, cfg.stroke_m)

        dyn = self.dyn
        self._body = (dyn.mass_kg, dyn.leg_mass_kg, *map(float, dyn.cog_m), *map(float, np.ravel(dyn.inertia)))
        self._w2 = self.omega_nom_rad_s ** 2
        self._j = np.empty((6, 6))
        self._m = np.empty((6, 6))
        self._k = np.empty((6, 1))      # K_i as a column: D's rows divided by it
        self._lengths = [0.0] * 6

    @property
    def refresh_numbers(self) -> dict[str, tuple[float, ...]]:
        """The floats the refresh multiplies by: the joints (A_i then B_i per leg) [m], the leg
        length at zero extension [m], the body (m, m_leg [kg], r_c [m], I [kg m^2]), the
        cylinder (beta_e [Pa], A1, A2 [m^2], the dead volumes [m^3], the stroke [m]) and w_nom^2."""
        st = self.stewart
        return {"stewart_joints_m": tuple(float(v) for a, b in st._legs for v in (*a, *b)),
                "leg_length_min_m": (float(st.length_min_m),), "body": tuple(float(v) for v in self._body),
                "cylinder": tuple(float(v) for v in self._cylinder), "omega_nom_sq": (float(self._w2),)}

    def refresh(self, pose) -> bool:
        """Recompute D and D^-1 (as lists) at ``pose``; False (D kept) if it is not finite or
        not invertible there. The same D as :meth:`matrix` (to rounding: M(q) and K_h(q) on
        floats here, the 6 x 6 inverses and products in numpy)."""
        try:
            d = self._d(pose)
            di = np.linalg.inv(d)
            # one test of every entry of both: a sum is finite only if each term is (or, at
            # entries near 1e308, which no D of a rig has, it overflows: refused as well)
            if not math.isfinite(float(d.sum()) + float(di.sum())):
                return False
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError, OverflowError):
            return False
        self.rows, self.inv_rows = d.tolist(), di.tolist()
        self.pose_at = [float(v) for v in pose]
        return True

    def _d(self, pose) -> np.ndarray:
        """D(q) = w_nom^2 K_h(q)^-1 J^-T M(q) J^-1 by ``laws.platform.decoupling_refresh`` (the
        generated C core's refresh evaluates the same laws): J(q) and M(q) on floats, packed
        into their buffers, the products and inverses in numpy."""
        q = [float(v) for v in pose]
        lengths = self._lengths
        r0, r1, r2, r3, r4, r5 = self.stewart.jacobian_rows(q, lengths)
        j = self._j
        _pack36(j, 0, *r0, *r1, *r2, *r3, *r4, *r5)        # (into the buffer: no nested-list parse)
        mm = self._m
        _pack36(mm, 0, *body_mass_entries(q, self._body))
        k = self._k
        _pack6(k, 0, *cylinder_stiffness(lengths, self._cylinder, self.stewart.length_min_m))
        return decoupling_of(j, mm, k, self._w2, self._body[1], NUMPY_OPS)

    def stiffness(self, pose) -> np.ndarray:
        """K_i [N/m] at the legs' extensions at ``pose`` (clipped to the stroke)."""
        beta, a1, a2, v1_dead, v2_dead, stroke = self._cylinder
        st = self.stewart
        pos = np.clip(st.inverse(np.asarray(pose, dtype=float)) - st.length_min_m, 0.0, stroke)
        out = np.empty(len(pos))
        for i, y in enumerate(pos):
            y = float(y)
            v1 = v1_dead + a1 * y
            v2 = v2_dead + a2 * (stroke - y)
            out[i] = beta * (a1 * a1 / v1 + a2 * a2 / v2)
        return out


class LegServoSettings(NamedTuple):
    """The servos' settings beyond the laws' coefficients (SI), built once at activation from
    the verified gain file (``Controller.from_gain_file``).

    Attributes
    ----------
    plausible_low_m, plausible_high_m
        Leg-length window [m]: an LVDT reading outside (low, high) is no length, and the leg
        runs on its observer's prediction (the controller takes the stroke's ends widened by
        ``LVDT_PLAUSIBLE_M``).
    glitch_m
        A reading further than this from the one-tick prediction is a glitch [m]
        (``[runtime] lvdt_innovation_max_m``).
    fault_ticks
        Consecutive glitches of one leg that make a sensor fault [ticks]
        (``[runtime] sensor_fault_ticks``).
    watchdog_gain
        Step of the watchdog's first-order averages [1]: servo period / ``[runtime] watchdog_s``
        (at most 1).
    watchdog_duty_max
        Fraction of ticks saturated, or off by more than ``leg_error_max_m``, above which the
        watchdog faults [1] (``[runtime] watchdog_duty_max``).
    leg_error_max_m
        Leg tracking error the watchdog counts as divergence [m] (``[runtime] leg_error_max_m``).
    jam
        The jam detector's :class:`~umbilical_design.laws.hydraulic.jam.JamSettings` (None: none).

    Examples
    --------
    >>> s = LegServoSettings(plausible_low_m=1.0, plausible_high_m=2.0, glitch_m=0.01, fault_ticks=3,
    ...                      watchdog_gain=0.002 / 0.5, watchdog_duty_max=0.5, leg_error_max_m=0.02)
    >>> s.plausible_low_m < 1.4 < s.plausible_high_m, round(s.watchdog_gain, 6)
    (True, 0.004)
    """

    plausible_low_m: float      # a reading outside (low, high) is no length: the leg runs on its prediction
    plausible_high_m: float
    glitch_m: float             # [runtime] lvdt_innovation_max_m
    fault_ticks: int            # [runtime] sensor_fault_ticks
    watchdog_gain: float        # servo period / [runtime] watchdog_s: the averaging's step
    watchdog_duty_max: float    # [runtime] watchdog_duty_max
    leg_error_max_m: float      # [runtime] leg_error_max_m
    jam: JamSettings | None = None   # hydraulic.jam (None: no jam detector)


@delegate(*(f.name for f in fields(LegServoState) if f.name != "decoupling"))
class LegServos:
    """Observer, three-state law, compensation and watchdog of the six legs.

    Parameters
    ----------
    observer
        :class:`~umbilical_design.laws.hydraulic.observer.ObserverCoefficients` of the sampled loop
        check-gains verified.
    gains
        :class:`~umbilical_design.laws.hydraulic.command.ThreeStateGains`.
    compensation
        The flow compensation, or None (an uncompensated design).
    settings
        :class:`LegServoSettings`.
    decoupling
        A :class:`~umbilical_design.laws.platform.decoupling.LegSpaceDecoupling` (its D refreshed by
        the caller), or None: the valves get the three-state command itself.
    state
        The :class:`~.state_parts.LegServoState` it works in (default: its own); ``x``, ``u``,
        ``valve``, ... read and write it.

    Examples
    --------
    >>> from umbilical_design.laws.hydraulic.observer import ObserverCoefficients
    >>> obs = ObserverCoefficients(1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.5, 0, 0)
    >>> s = LegServos(obs, ThreeStateGains(100.0, 0.0, 0.0, 10.0), None,
    ...               LegServoSettings(1.0, 2.0, 0.01, 3, 0.01, 0.5, 0.02))
    >>> s.start([1.4] * 6)
    >>> s.predict([1.4] * 6), s.command([1.401] * 6, [1.4] * 6, None), round(s.valve[0], 9)
    ('', '', 0.1)
    """

    __slots__ = ("obs", "gains", "comp", "settings", "state", "_no_legs", "decoupling", "jam", "_innovation")
    SCRATCH = ("_innovation",)      # this tick's innovations for the jam detector, rewritten first

    def __init__(self, observer: ObserverCoefficients, gains: ThreeStateGains,
                 compensation: FlowCompensation | None, settings: LegServoSettings,
                 decoupling: LegSpaceDecoupling | None = None, state: LegServoState | None = None) -> None:
        self.obs, self.gains, self.comp, self.settings = observer, gains, compensation, settings
        self.decoupling = decoupling
        self.state = ws = LegServoState() if state is None else state
        # D(q)'s rows live in the state too (refreshed in the tick)
        ws.decoupling = getattr(decoupling, "state", None)
        self._no_legs = [math.nan] * 6       # the correction's input without a reading (a constant)
        self.jam = None if settings.jam is None else JamDetector(settings.jam, ws)
        self._innovation = [0.0] * 6         # this tick's innovations (scratch)

    def start(self, lengths_m: list) -> None:
        """At rest at the measured lengths, commands zero."""
        ws = self.state
        x = ws.x
        x.length_m[:] = lengths_m
        x.velocity_m_s[:] = x.accel_m_s2[:] = [0.0] * 6
        ws.u[:] = [0.0] * 6
        ws.drive[:] = [0.0] * 6
        ws.glitches[:] = [0] * 6
        ws.saturated_duty = ws.error_duty = 0.0
        ws.innovation_avg[:] = [0.0] * 6
        ws.allowance_avg[:] = [0.0] * 6

    def predict(self, legs: list | None) -> str:
        """This tick's prediction; with screened ``legs``, the glitch gate (a glitching reading is
        replaced in ``legs`` by its prediction). Returns a persistent glitch's fault, or ''."""
        ws = self.state
        observer_predict(self.obs, ws.x, ws.u, ws.pred)
        if legs is None:
            return ""
        q0 = ws.pred.length_m
        limit, count, st = self.settings.glitch_m, ws.glitches, self.settings
        a0, a1, a2, a3, a4, a5 = q0
        m0, m1, m2, m3, m4, m5 = legs
        if (abs(m0 - a0) <= limit and abs(m1 - a1) <= limit and abs(m2 - a2) <= limit and abs(m3 - a3) <= limit
                and abs(m4 - a4) <= limit and abs(m5 - a5) <= limit):
            # every reading near its prediction (the usual tick): the loop's outcome without the loop
            if count[0] or count[1] or count[2] or count[3] or count[4] or count[5]:
                count[:] = _NO_GLITCHES
            return ""
        fault = ""
        for i in range(6):
            pl = q0[i]
            if abs(legs[i] - pl) > limit:
                count[i] += 1
                if count[i] >= st.fault_ticks and not fault:
                    fault = (f"leg {i + 1} LVDT {abs(legs[i] - pl) * 1e3:.3g} mm off its prediction for "
                             f"{count[i]} ticks (limit {limit * 1e3:g} mm)")
                legs[i] = pl
            elif count[i]:
                count[i] = 0
        return fault

    def command(self, leg_reference_m: list, legs: list | None, pressures: list | None) -> str:
        """Correct, command, compensate into ``valve``; the watchdog's fault, or ''."""
        ws = self.state
        st, x, u, valve = self.settings, ws.x, ws.u, ws.valve
        jam = self.jam
        if jam is not None:          # (before x and u are rewritten: this tick's prediction assumed u)
            e, pred, lo, hi = self._innovation, ws.pred.length_m, st.plausible_low_m, st.plausible_high_m
            for i in range(6):
                li = legs[i] if legs is not None else math.nan
                e[i] = li - pred[i] if lo < li < hi else math.nan
            jammed = jam.update(e, u, x.velocity_m_s)
        else:
            jammed = -1
        observer_correct(self.obs, ws.pred, legs if legs is not None else self._no_legs,
                         st.plausible_low_m, st.plausible_high_m, x)
        length = x.length_m
        three_state_commands(self.gains, leg_reference_m, length, x.velocity_m_s, x.accel_m_s2, u)
        dec, u_max = self.decoupling, self.gains.input_max_v
        if dec is None:
            drive = u
        else:
            drive = ws.drive
            d = ws.decoupling or dec          # (a plain LegSpaceDecoupling keeps its own rows)
            if decoupled_commands(d.rows, u, x.velocity_m_s, dec.inv_k_sh, u_max, drive):
                observer_inputs(d.inv_rows, drive, x.velocity_m_s, dec.inv_k_sh, u)
        valve[:] = drive
        comp = self.comp
        if comp is not None and pressures is not None:
            comp.apply_legs(drive, pressures, valve)     # where a sensor is fitted (NaN: none)
        # watchdog: sustained saturation, or legs that do not follow their references
        e_max, g = st.leg_error_max_m, st.watchdog_gain
        sat = 1.0 if max(drive) >= u_max or min(drive) <= -u_max else 0.0
        ws.saturated_duty += g * (sat - ws.saturated_duty)
        ws.divergence_tick += 1
        if ws.divergence_tick == DIVERGENCE_EVERY:               # the legs' errors: every few ticks
            ws.divergence_tick = 0
            off = 0.0
            for i in range(6):
                d = leg_reference_m[i] - length[i]
                if d > e_max or d < -e_max:
                    off = 1.0
                    break
            ws.error_duty += min(1.0, DIVERGENCE_EVERY * g) * (off - ws.error_duty)
        if jammed >= 0:
            avg, lim = jam.excess_m(jammed)
            return (f"leg {jammed + 1} jammed: its LVDT {avg * 1e3:+.3g} mm off its command's prediction "
                    f"(averaged over {jam.settings.window_s * 1e3:.3g} ms; limit "
                    f"{lim * 1e3:.3g} mm: the LVDT noise's false-alarm bound, the unmodelled load and the flow tolerance)")
        duty = st.watchdog_duty_max
        if ws.saturated_duty > duty:
            return (f"valves saturated on {ws.saturated_duty * 100:.0f} % of the ticks (averaged over "
                    f"[runtime] watchdog_s; limit {duty * 100:.0f} %)")
        if ws.error_duty > duty:
            e = max(abs(leg_reference_m[i] - length[i]) for i in range(6))
            return (f"legs off their references (now {e * 1e3:.3g} mm, limit {e_max * 1e3:g} mm) "
                    f"on {ws.error_duty * 100:.0f} % of the ticks (averaged over [runtime] watchdog_s; limit {duty * 100:.0f} %)")
        return ""
