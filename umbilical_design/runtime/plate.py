"""The force plate's reading made into the contact wrench (paper Fig. 19c): the plate measures
the inertial force and weight of the part in front of it as well as the contact, and the contact
gate (``[adaptive] contact_gate_n``, 0.5 N) and the force loop need the contact alone.

Per new force sample: ``contact = reading - (W(q, q', q'') - W_rest(q_start))`` with W the front
part's inertial wrench (:class:`~umbilical_design.impedance.plate_inertia.PlateInertia`, its mass,
centre of gravity and inertia from the gain file's ``[plant.body]``), W_rest its weight at the
pose the runtime started in (the plate is tared at rest there), q the pose estimate and q', q''
the reference's rates through the designed servo loop and the plate's anti-aliasing low-pass
(``[sensors] force_filter_hz``: the reading lags the wrench by it, so the model must too)
(:class:`~umbilical_design.impedance.plate_inertia.ModelRates`).

With the front part's accelerometer (``[sensors] front_accelerometer``) the inertial force is
measured, not modelled: W's force is m_f times the accelerometer's specific force a_f - g (read
with the plate, through the same low-pass, at the same instant), and so is its moment's lever
term; the model gives only the front part's own rotational inertia (I_f alpha + omega x I_f
omega, 8 kg m^2 on the shipped rig). Why: the model's error is what the coupled platform does
beyond the designed per-leg loop -- its acceleration 1.6-2.9x the model's near the servo band,
4-15 ms late -- and the force loop closed around that residual, 1 + m_f s^2 dG A(s) = 0, is
unstable when m_f |dG| exceeds the impedance's mass (|dG| < 0.22 along x on the shipped rig,
0.25 laterally; the model's is 0.5-2): the safe stops of the docking simulation on the plate.

Why the reference through the loop, not the leg observer's l'' through the Jacobian: l'' carries
the LVDT noise differentiated twice (on the shipped rig its error is 0.33 / 1.3 / 1.6 m/s^2 RMS
in x / y / z while tracking the §5.3 sway, more than the platform's acceleration itself), and
240 kg turns every 0.002 m/s^2 into the gate's 0.5 N; the model is noise-free and its error
(0.10 / 0.42 / 0.36 m/s^2 RMS there) is what the loop does beyond its design.

The moment is then moved from the plate's origin to the connector face's centre
(``[docking] connector_face_m``), the point the contact wrench is about everywhere else (the
ideal contact sensor, the docking device, the runtime's rotational impedance): M_face = M_plate -
R (r_face - r_plate) x F. About the plate's origin a lateral contact force at the face reads as a
moment (0.2 m x 40 N = 8 N m on the shipped rig), the rotational impedance turns the platform by
it, the guide pins in their bores turn with it, and the latched connector oscillated at 12 Hz.
"""

from __future__ import annotations

import math

from ..laws.impedance.plate_inertia import ModelRates, PlateInertia, anti_alias_poles
from .state_parts import PlateState

__all__ = ["PlateCompensation"]


class PlateCompensation:
    """Called by the screen with each force reading: returns the contact wrench (reused list).

    Parameters
    ----------
    inertia
        The front part's :class:`~umbilical_design.impedance.plate_inertia.PlateInertia` (built
        from the runtime's config), or a ``[plant.body]`` to build it from.
    poles_re, poles_im
        ``[hydraulic] poles_re/poles_im`` [rad/s].
    dt_s
        The servo period [s].
    pose
        The pose estimate (a list the runtime refills in place).
    anti_alias_hz
        ``[sensors] force_filter_hz``: the plate's anti-aliasing low-pass [Hz] (0: none). The
        model's rates pass through the same filter, so what is taken out lags as the reading does.
    accelerometer
        ``[sensors] front_accelerometer``: the inertial force is the accelerometer's (each call
        then takes its reading, three finite floats), not the model's.
    face_m
        ``[docking] connector_face_m``: the point in {P} the contact moment is reported about [m].
    state
        The :class:`~.state_parts.PlateState` it works in (default: its own): the model's rates,
        the tare, the last sample's contact wrench.
    """

    __slots__ = ("inertia", "model", "pose", "accelerometer", "shift", "state", "_rate", "_inv_dt")
    SCRATCH = ("_rate",)            # advance()'s rates, rewritten first

    def __init__(self, inertia, poles_re, poles_im, dt_s: float, pose: list, anti_alias_hz: float = 0.0,
                 accelerometer: bool = False, face_m=None, state: PlateState | None = None) -> None:
        self.state = ws = PlateState() if state is None else state
        self.accelerometer = bool(accelerometer)
        inertia = inertia if isinstance(inertia, PlateInertia) else PlateInertia.from_body(inertia)
        inertia.state = ws.tare
        self.inertia = inertia
        face = (0.0, 0.0, 0.0) if face_m is None else tuple(float(v) for v in face_m)
        self.shift = tuple(f - p for f, p in zip(face, self.inertia.plate))   # plate origin -> face, {P} [m]
        aa_re, aa_im = anti_alias_poles(anti_alias_hz)
        self.model = ModelRates((*poles_re, *aa_re), (*poles_im, *aa_im), dt_s, state=ws.model)
        self.pose = pose           # the pose estimate: the pose estimator's list, read here (not changed)
        ws.stamp = math.nan
        ws.contact[:] = [0.0] * 6
        ws.prev[:] = [float(v) for v in pose]
        self._rate = [0.0] * 6
        self._inv_dt = 1.0 / dt_s
        self.start(pose)             # until the runtime starts: tared at the pose it was built with (home)

    def start(self, pose: list) -> None:
        """At rest at ``pose`` (the runtime's start): the tare and the model at rest."""
        ws = self.state
        self.inertia.tare(pose)
        self.model.reset()
        ws.prev[:] = pose
        ws.stamp = math.nan

    def advance(self, reference: list) -> None:
        """Each servo tick, after the reference: the model's rates one tick on, driven by the
        reference pose's own difference over the tick (what the legs are given, whatever rate
        the reference generator reports)."""
        prev, rate, k = self.state.prev, self._rate, self._inv_dt
        for i in range(6):
            rate[i] = (reference[i] - prev[i]) * k
            prev[i] = reference[i]
        self.model.update(rate)

    def __call__(self, stamp_s: float, reading: list, specific_force=None) -> list:
        """The contact wrench from the tared ``reading`` of the sample stamped ``stamp_s`` (and,
        with the accelerometer, its ``specific_force`` of the same sample [m/s^2]; the screen has
        checked both finite)."""
        ws = self.state
        if stamp_s != ws.stamp:
            ws.stamp = stamp_s
            m = self.model.state
            if self.accelerometer:
                ws.contact[:] = self.inertia.contact_wrench_measured(reading, specific_force, self.pose, m.rates,
                                                                    m.accelerations)
            else:
                ws.contact[:] = self.inertia.contact_wrench(reading, self.pose, m.rates, m.accelerations)
            r, (sx, sy, sz), c = self.inertia.rot, self.shift, ws.contact
            dx = r[0] * sx + r[1] * sy + r[2] * sz
            dy = r[3] * sx + r[4] * sy + r[5] * sz
            dz = r[6] * sx + r[7] * sy + r[8] * sz
            fx, fy, fz = c[0], c[1], c[2]
            c[3] -= dy * fz - dz * fy
            c[4] -= dz * fx - dx * fz
            c[5] -= dx * fy - dy * fx
        return ws.contact
