"""The undock while latched: relax, then open the latch, then (``runtime.pin``) withdraw
along -x until the pins are out, then home.

Why: latched, the admittance's drag b_f v holds the port's mount deflected (80 N at 100 mm/s,
8 mm on the rig's 1e4 N/m mount). Opened there, the latch lets the port spring back across the
pins' clearance onto the bores: 428 N 16 ms after the unlatch in ``simulate-docking --scenario
following --force-sensor contact``, with the admittance's state continuous and the withdrawal
not even started (the same spike with it held at zero speed). So the load must be gone before
the latch opens:

1. RELAXING (on the undock request while latched): the translations' damper acts on the speed
   less its low pass u_r (``runtime.cartesian`` ``RELAX``: m_f x'' + b_f (x' - u_r) + b_h (x' - u)
   = -f): the latched connector moves with the port, so u_r is the port's speed and the drag fades
   at ``[compliance] undock_relax_corner_rad_s`` while the port sways; done once the
   contact force's lateral part (y, z) has stayed under ``undock_relaxed_force_n`` for
   ``undock_relaxed_hold_s``. Lateral: released, the mount's lateral deflection springs the port
   across the pins' bore clearance onto a pin (``verify.undock.release_strike_n``); along x the
   pins slide in their bores and the faces either stay in contact (pushed) or part (pulled) --
   nothing crosses a clearance. (On the whole translation, sec. 5.2's 10 mm/s in x held 30-40 N
   of the x drag between the reversals, and a 10 N threshold was never met within 10 s.);
2. RELEASING: ``Command.release_latch`` is set (the docking device opens the latch on it) until
   the measurement's ``latched`` goes false; then the phase machine gets the undock (following ->
   returning) and the return withdraws first, the relaxation's feed-forward handed over to the
   following's drag within a few force samples (``CartesianImpedance.withdraw``);

and either not done in time (``undock_relax_timeout_s``, ``latch_open_timeout_s``) is a fault:
the safe stop, compliant because the connector is latched. A 'stop' request passes at any time.
:class:`UndockSequence` is the logic on plain floats; :class:`Undocking` the controller's mixin.
"""

from __future__ import annotations

import math
from enum import IntEnum

from .cartesian import RELAX
from ..core.statefields import delegate
from .phases import _FOLLOWING
from .state_parts import UndockState

__all__ = ["IDLE", "RELAXING", "RELEASING", "UndockSequence", "UndockStep", "Undocking", "undock_from"]


class UndockStep(IntEnum):
    """The undock's sub-phase while following (module docstring): none asked, relaxing, the
    latch commanded open."""

    IDLE = 0
    RELAXING = 1
    RELEASING = 2


IDLE, RELAXING, RELEASING = UndockStep.IDLE, UndockStep.RELAXING, UndockStep.RELEASING


@delegate("stage", "t0", "under_since", "t_release", "release", "last_force_n")
class UndockSequence:
    """The relax-then-release logic (module docstring), one call per tick; its stage
    (:class:`UndockStep`) and times are its :class:`~.state_parts.UndockState` ``state``.

    Parameters
    ----------
    relaxed_force_n
        The contact force (translation magnitude) under which the connector counts as relaxed [N].
    hold_s
        ... for this long [s] (force samples' stamps).
    relax_timeout_s
        Not relaxed this long after the request [s]: a fault.
    latch_timeout_s
        The latch still reported closed this long after its release was commanded [s]: a fault.
    state
        The :class:`~.state_parts.UndockState` it works in (default: its own).

    Examples
    --------
    >>> u = UndockSequence(relaxed_force_n=20.0, hold_s=0.02, relax_timeout_s=5.0, latch_timeout_s=0.5)
    >>> u.step(0.0, following=True, latched=True, request="undock", force_t=0.0, force=(50.0, 0.0, 0.0))
    ('', '')
    >>> [u.step(t, following=True, latched=True, request="", force_t=t, force=(5.0, 0.0, 0.0))[0]
    ...  for t in (0.01, 0.02, 0.03)], u.release
    (['', '', ''], True)
    >>> u.step(0.04, following=True, latched=False, request="", force_t=0.04, force=(0.0, 0.0, 0.0))
    ('undock', '')
    """

    __slots__ = ("relaxed_force_n", "hold_s", "relax_timeout_s", "latch_timeout_s", "state")

    def __init__(self, *, relaxed_force_n: float, hold_s: float, relax_timeout_s: float,
                 latch_timeout_s: float, state: UndockState | None = None) -> None:
        self.state = UndockState() if state is None else state
        self.relaxed_force_n, self.hold_s = float(relaxed_force_n), float(hold_s)
        self.relax_timeout_s, self.latch_timeout_s = float(relax_timeout_s), float(latch_timeout_s)
        self.reset()

    def reset(self) -> None:
        ws = self.state
        ws.stage = IDLE
        ws.t0 = ws.under_since = ws.t_release = math.nan
        ws.release = False            # Command.release_latch
        ws.last_force_n = math.nan

    @property
    def mode(self):
        """The impedance's mode while following: ``RELAX`` once the undock began, else ``FOLLOW``
        (False: ``CartesianImpedance.step``'s following)."""
        return RELAX if self.state.stage != IDLE else False

    def step(self, t: float, *, following: bool, latched: bool, request: str, force_t: float, force) -> tuple:
        """This tick: ``(request for the phase machine, fault)``. ``following``: the phase machine
        is in the following phase; ``force_t``, ``force``: the latest force sample's stamp [s] and
        its translation part (fx, fy, fz) [N]."""
        ws = self.state
        if not following or request == "stop":
            if ws.stage != IDLE:
                self.reset()
            return request, ""
        if ws.stage == IDLE:
            if request != "undock" or not latched:
                return request, ""      # unlatched: the machine returns at once; else nothing asked
            ws.stage, ws.t0 = RELAXING, t
        if not latched:
            ws.release = False
            return "undock", ""         # the latch is open: following -> returning (the withdrawal first)
        if ws.stage == RELAXING:
            fy, fz = force[1], force[2]          # lateral: what crosses the bores' clearance (module docstring)
            mag = math.sqrt(fy * fy + fz * fz)
            ws.last_force_n = mag
            if mag < self.relaxed_force_n:           # (False while NaN)
                if ws.under_since != ws.under_since:
                    ws.under_since = force_t
            else:
                ws.under_since = math.nan
            if force_t - ws.under_since >= self.hold_s:
                ws.stage, ws.t_release, ws.release = RELEASING, t, True
            elif t - ws.t0 > self.relax_timeout_s:
                return "", (f"undock: the lateral contact force did not stay under {self.relaxed_force_n:g} N for "
                            f"{self.hold_s:g} s within {self.relax_timeout_s:g} s (last {mag:.3g} N); the latch "
                            "stays closed")
            return "", ""
        if t - ws.t_release > self.latch_timeout_s:
            ws.release = False
            return "", f"undock: the latch still reports closed {self.latch_timeout_s:g} s after its release was commanded"
        return "", ""


def undock_from(cfg) -> UndockSequence:
    """The sequence with the config's thresholds and timeouts (``[plant.compliance]``)."""
    return UndockSequence(relaxed_force_n=cfg.undock_relaxed_force_n, hold_s=cfg.undock_relaxed_hold_s,
                          relax_timeout_s=cfg.undock_relax_timeout_s, latch_timeout_s=cfg.latch_open_timeout_s)


class Undocking:
    """The Controller's undock step (module docstring); it uses its ``undock``, ``machine``,
    ``screen``, ``cmd`` and ``_note`` (``runtime.pin``)."""

    def _undock_step(self, request: str, latched: bool, fault: str = "") -> tuple:
        """``(request, fault)`` for the phase machine this tick; sets ``Command.release_latch``
        and logs each step of the sequence. A ``fault`` this tick (the screen's) ends the
        sequence: the safe stop follows, the latch stays as it is."""
        u = self.undock
        us = self.state.undock
        before = us.stage
        sc = self.state.screen
        if fault:
            u.reset()
            self.cmd.release_latch = False
            return request, ""
        request, fault = u.step(sc.t, following=self.state.machine.phase == _FOLLOWING, latched=latched,
                                request=request, force_t=sc.force_t_prev, force=sc.force)
        self.cmd.release_latch = us.release
        if us.stage != before:
            if us.stage == RELAXING:
                self._note(f"undock requested while latched: relaxing (compliant at zero force target, the drag "
                           f"fading) until the lateral contact force stays under {u.relaxed_force_n:g} N for {u.hold_s:g} s "
                           f"(within {u.relax_timeout_s:g} s)")
            elif us.stage == RELEASING:
                self._note(f"undock: relaxed ({u.last_force_n:.3g} N, under {u.relaxed_force_n:g} N for "
                           f"{u.hold_s:g} s); the latch commanded open")
        return request, fault

