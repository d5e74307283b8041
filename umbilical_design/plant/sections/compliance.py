"""Plant-file section ``[compliance]``: how the runtime meets, enters and follows the port once
the guide pins touch it: the insertion speed, and the admittance it follows the rocket
with while the pins are engaged or the connector latched (paper §1: "the robot must then have
considerable flexibility so that the rocket can easily guide the umbilical system"), with the
port motion that is judged against (§5.2's speeds). Declared once with unit, meaning and bounds
(loaded strictly by ``plant``).

The insertion speed: the approach slows to it once the pins' tips come within ``[runtime]
contact_window_m`` of the port face, and while docking out of contact (the pins in their bores
touch nothing along x) the estimate of where the port's face is (eq. 80's x_e~) advances at it,
so the connector moves on until it feels the port again. At speed v a stiff face is met with the
impedance's damper b_d v (x) as the first force: 10 mm/s costs 46 N at b_d = 4640 N s/m.

Why a second impedance: latched, vision sees the port held in the connector -- its own motion --
so eq. 45's X_d, X_d' from vision carry no news of the rocket and, fed back through the
tracker's lag, act as a negative mass (the connector rang at 50 N held still and went unstable at
100 mm/s). Engaged, the translations are an admittance at zero force target,
m_f x'' + b_f x' + b_h (x' - u) = -f, u' = w_u (x' - u): the rocket guides the connector
through the force alone. At constant speed it costs b_f v; b_h damps what is faster than w_u (the
servo's and the latched port's modes: the plain admittance m_f, b_f rang with the 20 kg port at
78 rad/s), and fades below it, so a triangle wave's reversal costs about k dv / w_u rather than
(b_f + b_h) dv (``impedance.latched``: the verdicts).

The undock: the latch never opens under load. Latched, the admittance's drag b_f v
holds the port's mount deflected (80 N at 100 mm/s: 8 mm on a 1e4 N/m mount); a latch opened
there lets the port spring back across the pins' clearance onto the bores (428 N 16 ms after
the unlatch, measured). So on an undock request the runtime first RELAXES: the damper acts on
the connector's speed less its low pass u_r (the port's speed, as the latched connector itself
moves with it), m_f x'' + b_f (x' - u_r) + b_h (x' - u) = -f, so the drag fades at the relax corner
``undock_relax_corner_rad_s`` while the port sways; once the lateral contact force has stayed under ``undock_relaxed_force_n`` for
``undock_relaxed_hold_s`` it commands the latch open, and after ``latch_open_timeout_s`` without
the latch reporting open, or ``undock_relax_timeout_s`` without relaxing, it takes the compliant
safe stop instead (``runtime.undock``).

Every key has a declared default (the shipped rig's): a plant file may leave out any of them, or
the whole section (:data:`DEFAULT_COMPLIANCE`).
Axes: x (insertion), y, z.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.schema import check_bounds, literal_defaults, param
from ...core.errors import ParameterError


def _three(unit: str, doc: str, **bounds: float):
    return param(unit=unit, doc=doc + " (x, y, z)", kind=list, length=3, **bounds)


@dataclass(frozen=True, kw_only=True)
class Compliance:
    """The insertion speed; the engaged/latched admittance per translation axis and the port
    motion it is designed for (``impedance.latched``: the verdicts; ``runtime.cartesian``: the law)."""

    enabled: bool = param(unit="", doc="the runtime's pin-aware docking: the slow last approach, docking once the "
                          "pins reach the port, the insertion's search, the engaged admittance (false: a port face with "
                          "no guide pins -- the test plants of sim.reference_plant --, the docking impedance on the tracked port "
                          "throughout)", kind=bool, default=True,
                          why='the shipped rig has guide pins')
    insertion_speed_m_s: float = param(unit="m/s", doc="the approach's speed once the pins come within the contact "
                                       "window, and the speed the face estimate advances at while docking out of "
                                       "contact", gt=0, le=1, default=0.01,
                                       why='10 mm/s meets the port with about 46 N through the x damper')
    insertion_force_n: float = param(unit="N", doc="docking with the port's face still ahead, the insertion goes on "
                                     "while it pushes at most this along x (the bores' friction)", gt=0, lt=1e4, default=40.0,
                                     why='two pins at mu 0.15 against about 80 N of lateral force: 24 N of friction')
    latched_mass: tuple[float, ...] = _three("kg", "the admittance's mass m_f (pins engaged, latched)", gt=0, lt=1e5, default=(60.0, 60.0, 60.0),
                                             why='three times the 20 kg port the latch holds')
    latched_damping: tuple[float, ...] = _three("N s/m", "the admittance's damping b_f at low frequency, on the "
                                                "connector's speed (pins engaged, latched)", ge=0, lt=1e6, default=(3000.0, 800.0, 800.0),
                                                why="the least force at section 5.2's speeds the latched verdicts pass")
    latched_damping_hf: tuple[float, ...] = _three("N s/m", "its added damping b_h on the speed's change: on "
                                                   "x' - u, u the speed low-passed at latched_washout_rad_s", ge=0,
                                                   lt=1e6, default=(0.0, 0.0, 0.0),
                                                   why='0: the plain admittance')
    latched_washout_rad_s: float = param(unit="rad/s", doc="the corner of the low pass u (below it b_h fades)",
                                         gt=0, lt=1e3, default=10.0,
                                         why="the shipped rig's washout corner")
    latched_stiffness_min_n_per_m: float = param(unit="N/m", doc="the least stiffness of the port's mount as the "
                                                 "latched connector feels it (the latch in series with the mount)",
                                                 gt=0, lt=1e9, default=4000.0,
                                                 why="the shipped port's 1e4 N/m mount divided by 2.5")
    latched_stiffness_max_n_per_m: float = param(unit="N/m", doc="the largest (at least the least)", gt=0, lt=1e9, default=25000.0,
                                                 why="the shipped port's 1e4 N/m mount times 2.5")
    latched_port_speed_m_s: tuple[float, ...] = _three("m/s", "port speed to follow while latched (triangle waves: the "
                                               "speed reverses at each end)", ge=0, le=10, default=(0.01, 0.1, 0.08),
                                                       why='section 5.2: 100 mm/s in y, 80 mm/s in z; x 10 mm/s')
    latched_port_amplitude_m: tuple[float, ...] = _three("m", "the triangle waves' amplitude while latched", ge=0, le=10, default=(0.01, 0.1, 0.1),
                                                         why='section 5.2: +-100 mm in y and z; x +-10 mm')

    undock_relaxed_force_n: float = param(unit="N", doc="the undock's relaxation is done once the contact force's "
                                          "lateral part (y, z) has stayed under this (the load the latch may release "
                                          "across the bores' clearance; below limits.contact_force_limit_n)",
                                          gt=0, lt=1e4, default=10.0,
                                          why="16 sigma of the compensated plate's noise; a release from it strikes a pin under the force limit")
    undock_relaxed_hold_s: float = param(unit="s", doc="... for this long (at least two force periods)", gt=0, le=10, default=0.2,
                                         why='20 force samples')
    undock_relax_timeout_s: float = param(unit="s", doc="an undock not relaxed this long after its request ends in "
                                          "the compliant safe stop (longer than the hold plus a reversal of the "
                                          "latched port motion)", gt=0, le=600, default=10.0,
                                          why="five y reversals of section 5.2's sway")
    undock_relax_corner_rad_s: float = param(unit="rad/s", doc="the corner of the relaxation's low pass u_r of the "
                                             "speed (below the latched mount's resonance, so the relaxed damper "
                                             "still damps it; fast enough to relax between the latched port "
                                             "motion's reversals)", gt=0, lt=1e3, default=3.0,
                                             why="under the latched mount's 7 rad/s resonance")
    latch_open_timeout_s: float = param(unit="s", doc="the latch commanded open and still reported closed this long "
                                        "later: the compliant safe stop", gt=0, le=60, default=0.5,
                                        why="the shipped latch's response")
    withdraw_speed_m_s: float = param(unit="m/s", doc="the speed along -x at which the return (and the retract) "
                                      "withdraws the pins until they are out (at most the legs' and the reference's "
                                      "speed limits)", gt=0, le=1, default=0.2,
                                      why="the chamfer's clearance opens faster than the port swings back after a reversal")

    def __post_init__(self) -> None:
        check_bounds(self, "compliance.")
        if self.latched_stiffness_max_n_per_m < self.latched_stiffness_min_n_per_m:
            raise ParameterError("compliance.latched_stiffness_max_n_per_m", self.latched_stiffness_max_n_per_m,
                                 f"must be at least compliance.latched_stiffness_min_n_per_m = "
                                 f"{self.latched_stiffness_min_n_per_m:g} N/m")


DEFAULT_COMPLIANCE = Compliance(**literal_defaults(Compliance))
"""The section a plant file without ``[compliance]`` gets: every field's declared default."""
