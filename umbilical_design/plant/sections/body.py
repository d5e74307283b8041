"""Plant-file sections of the moving body (``[body]``) and of the workspace to prove
(``[workspace]``): declared once with unit, meaning and bounds, loaded strictly by ``plant``.

Frames as in :class:`~umbilical_design.plant.file.StewartGeometry`: base {B} with x the insertion
axis (towards the rocket), z up; platform {P} at the platform joint circle's centre.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ...core.schema import check_bounds, param
from ...core.errors import ParameterError


def _vec(unit: str, doc: str, n: int = 3, **bounds: float):
    return param(unit=unit, doc=doc, kind=list, length=n, **bounds)


def inertia_matrix(six: tuple[float, ...]) -> Any:
    """3 x 3 inertia tensor [kg m^2] from (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) (numpy array)."""
    import numpy as np

    ixx, iyy, izz, ixy, ixz, iyz = six
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def _check_inertia(name: str, six: tuple[float, ...]) -> None:
    """A physical inertia tensor: positive definite and its principal moments obey the
    triangle inequality (I1 + I2 >= I3)."""
    import numpy as np

    ev = np.linalg.eigvalsh(inertia_matrix(six))
    moments = ", ".join(f"{v:.6g}" for v in ev)
    if ev[0] <= 0.0:
        raise ParameterError(name, list(six), f"must be positive definite (principal moments {moments} kg m^2)")
    if ev[0] + ev[1] < ev[2] * (1.0 - 1e-9):
        raise ParameterError(name, list(six), f"principal moments must obey I1 + I2 >= I3 (found {moments} kg m^2)")


@dataclass(frozen=True, kw_only=True)
class Body:
    """What the six legs carry (eq. 14's M(q) and G(q)): platform, force plate, docking device
    and connector as one rigid body, with the part in front of the force plate (docking device
    and connector) given separately because the plate measures its inertial force (Fig. 19c).
    """

    mass_kg: float = param(unit="kg", doc="mass of everything the legs carry (the front part included)", gt=0, lt=1e6)
    cog_m: tuple[float, ...] = _vec("m", "centre of gravity in {P} (x, y, z)")
    inertia_kg_m2: tuple[float, ...] = _vec("kg m^2", "inertia about the centre of gravity in {P} axes "
                                            "(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)", 6)
    front_mass_kg: float = param(unit="kg", doc="mass in front of the force plate (docking device, connector)", ge=0, lt=1e6)
    front_cog_m: tuple[float, ...] = _vec("m", "its centre of gravity in {P} (x, y, z)")
    front_inertia_kg_m2: tuple[float, ...] = _vec("kg m^2", "its inertia about its own centre of gravity in {P} axes "
                                                  "(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)", 6)
    force_plate_m: tuple[float, ...] = _vec("m", "origin of the force plate's measuring frame in {P} (x, y, z)")
    gravity_m_s2: tuple[float, ...] = _vec("m/s^2", "gravity vector in {B} (x, y, z)", default=(0.0, 0.0, -9.81),
                                           why='-z in {B}: a base mounted level')
    leg_moving_mass_kg: float = param(unit="kg", doc="piston, rod and rod eye of one leg, moving along the leg axis", ge=0, lt=1e4)

    def __post_init__(self) -> None:
        check_bounds(self, "body.")
        _check_inertia("body.inertia_kg_m2", self.inertia_kg_m2)
        if self.front_mass_kg >= self.mass_kg:
            raise ParameterError("body.front_mass_kg", self.front_mass_kg,
                                 f"must be below body.mass_kg = {self.mass_kg:g} kg (it is part of it)")
        if self.front_mass_kg > 0:
            _check_inertia("body.front_inertia_kg_m2", self.front_inertia_kg_m2)
        g = sum(v * v for v in self.gravity_m_s2) ** 0.5
        if g > 30.0:
            raise ParameterError("body.gravity_m_s2", list(self.gravity_m_s2), "must have a magnitude <= 30 m/s^2")

    @property
    def inertia(self) -> Any:
        """3 x 3 inertia about the centre of gravity, {P} axes [kg m^2]."""
        return inertia_matrix(self.inertia_kg_m2)


@dataclass(frozen=True, kw_only=True)
class Workspace:
    """The poses the design must hold on: a grid over position offsets from the home pose and
    orientations (roll, pitch, yaw of R = Rz Ry Rx), both ends of every range included, so the
    corners are in it; and the least damping ratio every pole of the coupled loop must keep."""

    translation_min_m: tuple[float, ...] = _vec("m", "lowest offset from home in x, y, z", lt=0.0, default=(-0.02, -0.1, -0.1),
                                                why="the shipped rig's proof box: x -20 mm (home's lag), y, z -100 mm (section 5.2); must lie within your legs' stroke")
    translation_max_m: tuple[float, ...] = _vec("m", "highest offset from home in x, y, z", gt=0.0, default=(0.15, 0.1, 0.1),
                                                why="the shipped rig's proof box: x +150 mm (the docked poses), y, z +100 mm (section 5.2)")
    rotation_min_rad: tuple[float, ...] = _vec("rad", "lowest roll, pitch, yaw", le=0.0, gt=-1.0, default=(-0.05236, -0.05236, -0.05236),
                                               why='-3 deg in roll, pitch and yaw')
    rotation_max_rad: tuple[float, ...] = _vec("rad", "highest roll, pitch, yaw", ge=0.0, lt=1.0, default=(0.05236, 0.05236, 0.05236),
                                               why='+3 deg in roll, pitch and yaw')
    translation_points: int = param(unit="", doc="grid points per translation axis, ends included", kind=int, ge=2, le=21, default=3,
                                    why='both ends and the middle of each translation range')
    rotation_points: int = param(unit="", doc="grid points per rotation axis, ends included (1: zero only)", kind=int, ge=1, le=21, default=2,
                                 why='both ends of each rotation range: every corner of the box')
    min_coupled_damping: float = param(unit="1", doc="least damping ratio of any pole of the coupled loop at any grid pose", ge=0, lt=1, default=0.15,
                                       why="0.15, the low end of the paper's hydraulic damping band 0.15-0.3")
    compute_delay_ticks: int = param(unit="ticks", doc="compute delay of the sampled coupled proof: 1 = the command of a "
                                                       "tick is written at the period's end (read, compute, write within "
                                                       "the period) and acts over the next one; 0 = written at the read",
                                     kind=int, ge=0, le=1, default=0,
                                     why="the proof as the shipped designs meet it; 1 is the runtime's worst case, "
                                         "which they do not yet meet (design --robust reports both)")
    from_mission: bool = param(unit="", doc="the box is the mission's port envelope, the legs' reach permitting, as "
                                           "`umbilical-design workspace --from-mission` derives and prints it; "
                                           "check-gains refuses a box that differs from the derivation",
                               kind=bool, default=False, why="a box set by hand, as every plant file before the derivation")

    def __post_init__(self) -> None:
        check_bounds(self, "workspace.")
        if self.rotation_points > 1 and all(lo == hi for lo, hi in zip(self.rotation_min_rad, self.rotation_max_rad)):
            raise ParameterError("workspace.rotation_points", self.rotation_points,
                                 "must be 1 when every rotation range is empty")
        n = self.translation_points**3 * self.rotation_points**3
        if n > 20000:
            raise ParameterError("workspace.translation_points", self.translation_points,
                                 f"the grid would hold {n} poses; keep translation_points^3 x rotation_points^3 <= 20000")

    @property
    def grid_size(self) -> int:
        return self.translation_points**3 * self.rotation_points**3

    def offsets(self) -> Any:
        """Every grid pose as an offset from home (n x 6: x, y, z [m], roll, pitch, yaw [rad]);
        the home pose first, then the product grid in C order (x slowest)."""
        import numpy as np

        axes = [np.linspace(lo, hi, self.translation_points)
                for lo, hi in zip(self.translation_min_m, self.translation_max_m)]
        if self.rotation_points == 1:
            axes += [np.zeros(1)] * 3
        else:
            axes += [np.linspace(lo, hi, self.rotation_points)
                     for lo, hi in zip(self.rotation_min_rad, self.rotation_max_rad)]
        mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 6)
        keep = ~np.all(np.abs(mesh) < 1e-15, axis=1)
        return np.vstack([np.zeros((1, 6)), mesh[keep]])
