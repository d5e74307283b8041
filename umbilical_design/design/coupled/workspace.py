"""The coupled loop proven over the declared workspace (``[workspace]``): every grid pose's
linearised loop (``coupled``), its least damping, modal masses, leg stiffness, gravity load and
reach, and the worst pose. Pure computation; ``reports.workspace_plots`` draws it and the
``workspace`` command writes it."""

from __future__ import annotations

import functools
import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from ...numerics.stacks import eigvals_stack
from ...plant.file import Plant
from .coupled import CoupledModel, least_damping
from .decay import required_decay_rate_rad_s
from ...laws.platform.decoupling import LegSpaceDecoupling
from .sampled import runtime_sampling
from ...laws.platform.rigid_body import PlatformDynamics

Array = npt.NDArray[np.float64]
POSE_CONVENTION = ("q = [x, y, z, roll, pitch, yaw] of {P} in {B} [m, rad], R = Rz(yaw) Ry(pitch) Rx(roll); "
                   "{B}: x the insertion axis (towards the rocket), z up; J = dl/dq")


@dataclass(frozen=True)
class PoseRecord:
    """One grid pose of the coupled loop (SI)."""

    pose: Array
    leg_lengths_m: Array
    leg_stiffness_n_per_m: Array
    omega_h_rad_s: Array                 # per leg, sqrt(K_i / m_l) with the design mass
    load_pressure_ratio: Array           # p_L0 / p_s per leg
    modal_masses_kg: Array
    lowest_platform_frequency_rad_s: float
    least_damping: float
    max_real_part_rad_s: float
    worst_pole: complex
    stroke_margin_m: float               # least distance of a leg from a stroke end (< 0: outside)
    sampled_least_damping: float | None = None    # the runtime's sampled loop with its observer
    sampled_radius: float | None = None
    sampled_worst_pole: complex | None = None
    sampled_decay_rate_rad_s: float | None = None  # -ln(sampled_radius) / T [rad/s]

    @property
    def decay_rate_rad_s(self) -> float:
        """The slowest pole's decay rate [rad/s] (``decay``): of the sampled loop where computed
        and slower, else of the continuous one."""
        cont = -self.max_real_part_rad_s
        return cont if self.sampled_decay_rate_rad_s is None else min(cont, self.sampled_decay_rate_rad_s)

    @property
    def damping_pole(self) -> complex:
        """The pole with the least damping: of the sampled loop when that one is worse."""
        if self.sampled_least_damping is not None and self.sampled_least_damping < self.least_damping:
            return self.sampled_worst_pole
        return self.worst_pole

    @property
    def damping(self) -> float:
        """The least damping the proof holds to: of the sampled loop where computed, else continuous."""
        return self.least_damping if self.sampled_least_damping is None else min(self.least_damping,
                                                                                 self.sampled_least_damping)

    def to_json(self) -> dict[str, Any]:
        return {"pose": self.pose.tolist(), "leg_lengths_m": self.leg_lengths_m.tolist(),
                "leg_stiffness_n_per_m": self.leg_stiffness_n_per_m.tolist(),
                "modal_masses_kg": self.modal_masses_kg.tolist(), "least_damping": self.least_damping,
                "max_real_part_rad_s": self.max_real_part_rad_s,
                "worst_pole_rad_s": [self.worst_pole.real, self.worst_pole.imag],
                "omega_h_rad_s": self.omega_h_rad_s.tolist(),
                "load_pressure_ratio": self.load_pressure_ratio.tolist(),
                "lowest_platform_frequency_rad_s": self.lowest_platform_frequency_rad_s,
                "stroke_margin_m": self.stroke_margin_m,
                "sampled_least_damping": self.sampled_least_damping, "sampled_spectral_radius": self.sampled_radius,
                "decay_rate_rad_s": self.decay_rate_rad_s,
                "sampled_worst_pole_rad_s": None if self.sampled_worst_pole is None else
                [self.sampled_worst_pole.real, self.sampled_worst_pole.imag]}


@dataclass(frozen=True)
class WorkspaceResult:
    """The coupled loop over the grid."""

    plant: Plant
    gains: tuple
    cylinder_model: str
    compensated: bool
    valve_dynamics: bool
    records: tuple[PoseRecord, ...]
    required_min_damping: float
    offsets: Array = field(repr=False)
    decoupling: str = "none"         # the leg law the loop ran (dynamics.decoupling)
    decoupling_peak_entry: float = 1.0   # max |D_ij| over the grid (1: no decoupling, u = v)
    stack: "PoseStack | None" = field(default=None, repr=False, compare=False)   # the open loops it ran
    required_min_decay_rate_rad_s: float = 0.0   # sigma_min (``decay``): every pole's -Re(s) at least this

    @property
    def worst_index(self) -> int:
        return int(np.argmin([r.damping for r in self.records]))

    @property
    def worst(self) -> PoseRecord:
        return self.records[self.worst_index]

    @property
    def min_least_damping(self) -> float:
        """Least damping over the grid (continuous loop, and the sampled one where computed)."""
        return self.worst.damping

    @property
    def slowest_index(self) -> int:
        """The pose whose slowest pole decays slowest (``decay``)."""
        return int(np.argmin([r.decay_rate_rad_s for r in self.records]))

    @property
    def min_decay_rate_rad_s(self) -> float:
        """The least decay rate -Re(s) [rad/s] of any pole over the grid (continuous and sampled)."""
        return self.records[self.slowest_index].decay_rate_rad_s

    @property
    def decays(self) -> bool:
        """Every pole decays at least at ``required_min_decay_rate_rad_s``."""
        return self.min_decay_rate_rad_s >= self.required_min_decay_rate_rad_s

    @property
    def sampled(self) -> bool:
        return self.records[0].sampled_least_damping is not None

    @property
    def reachable(self) -> bool:
        return all(r.stroke_margin_m >= 0.0 for r in self.records)

    @property
    def ok(self) -> bool:
        return self.reachable and self.min_least_damping >= self.required_min_damping and self.decays

    def modal_mass_range_kg(self) -> tuple[float, float]:
        mm = np.array([r.modal_masses_kg for r in self.records])
        return float(mm.min()), float(mm.max())

    def to_json(self) -> dict[str, Any]:
        p = self.plant
        st = PlatformDynamics.from_plant(p).stewart
        b = p.body
        k = [np.broadcast_to(np.asarray(g, dtype=float), (6,)).tolist() for g in self.gains]
        return {
            "geometry": {"base_joints_m": st.base.T.tolist(), "platform_joints_m": st.platform.T.tolist(),
                         "home_pose": st.home.tolist(), "pose_convention": POSE_CONVENTION,
                         "leg_length_range_m": [st.length_min_m, st.length_max_m]},
            "body": {"mass_kg": b.mass_kg, "cog_m": list(b.cog_m), "inertia_kg_m2": b.inertia.tolist(),
                     "gravity_m_s2": list(b.gravity_m_s2), "leg_moving_mass_kg": b.leg_moving_mass_kg,
                     "front_mass_kg": b.front_mass_kg},
            "loop": {"gains": {"k_df": k[0], "k_vf": k[1], "k_af": k[2]}, "cylinder_model": self.cylinder_model,
                     "compensated": self.compensated, "valve_dynamics": self.valve_dynamics,
                     "decoupling": self.decoupling,
                     "design_mass_kg": p.cylinder.load_mass_kg},
            "poses": [r.to_json() for r in self.records],
            "grid_size": len(self.records),
            "required_min_damping": self.required_min_damping,
            "min_least_damping": self.min_least_damping,
            "required_min_decay_rate_rad_s": self.required_min_decay_rate_rad_s,
            "min_decay_rate_rad_s": self.min_decay_rate_rad_s,
            "slowest_pose": self.records[self.slowest_index].pose.tolist(),
            "min_least_damping_continuous": min(r.least_damping for r in self.records),
            "min_least_damping_sampled": (min(r.sampled_least_damping for r in self.records) if self.sampled else None),
            "worst_pose": self.worst.pose.tolist(),
            "worst_pole_rad_s": [self.worst.damping_pole.real, self.worst.damping_pole.imag],
            "modal_mass_range_kg": list(self.modal_mass_range_kg()),
            "reachable": self.reachable,
            "ok": self.ok,
        }


@dataclass(frozen=True)
class PoseStack:
    """Every grid pose's open loop of one coupled model, stacked (``CoupledModel.pose_matrices``
    once a pose): what the workspace proof, the flow-gain cases and the noise path share.

    Attributes
    ----------
    poses
        N x 6 [m, rad].
    a_p, b_p, law
        N x n x n, N x n x 6, N x 6 x n: x' = A_p x + B_p u, u = law x.
    m, j
        N x 6 x 6: M(q), J(q).
    legs
        Each pose's :class:`~.legs.LegOperatingPoint`.
    d
        N x 6 x 6: the leg law's D(q) (None without decoupling).
    sampled, sampled_z
        The sampled loops' transition matrices (``dynamics.sampled.sampled_matrices``) and their
        eigenvalues, when the proof computed them (None otherwise).
    cache
        What ``dynamics.noise_path.noise_paths`` solved on these loops (the stationary
        covariances, by what shapes them), for its next call on the same loops.
    """

    poses: Array
    a_p: Array
    b_p: Array
    law: Array
    m: Array
    j: Array
    legs: tuple
    d: Array | None
    sampled: Array | None = None
    sampled_z: Array | None = None
    cache: dict = field(default_factory=dict, compare=False, repr=False)   # noise_paths' covariances


OPEN_LOOPS_KEPT = 16
"""Open-loop sets :func:`pose_stack` keeps (a set: 217 poses of a 30-state loop, some 2 MB): the
robust design asks for the same few truths' open loops at every omega_nc it tries."""

_open_loops: OrderedDict = OrderedDict()
_open_lock = threading.Lock()


def pose_stack(cm: CoupledModel, poses: Array) -> PoseStack:
    """:class:`PoseStack` of ``cm`` at ``poses`` (N x 6). The open loops
    (``CoupledModel.open_loop``) are kept by value for the last :data:`OPEN_LOOPS_KEPT` models
    and pose sets (``CoupledModel.open_loop_key``: the plant and legs, not the gains): another
    model differing in its gains only gets them back and writes its own law on them, the same
    arithmetic as ``CoupledModel.pose_matrices`` (the same numbers to the bit)."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    per_pose = [cm.closed_with_law(q, part) for q, part in zip(poses, _open_loops_at(cm, poses))]
    return PoseStack(poses=poses, a_p=np.array([pm[0] for pm in per_pose]), b_p=np.array([pm[1] for pm in per_pose]),
                     law=np.array([pm[2] for pm in per_pose]), m=np.array([pm[3] for pm in per_pose]),
                     j=np.array([pm[4] for pm in per_pose]), legs=tuple(pm[5] for pm in per_pose),
                     d=None if cm.decoupling is None else np.array([pm[6] for pm in per_pose]))


def _open_loops_at(cm: CoupledModel, poses: Array) -> list:
    """``cm.open_loop`` at each pose, from the kept sets when an equal model asked for these poses."""
    key = cm.open_loop_key()
    if key is None:
        return [cm.open_loop(q) for q in poses]
    key = (key, poses.shape, poses.tobytes())
    with _open_lock:
        parts = _open_loops.get(key)
        if parts is not None:
            _open_loops.move_to_end(key)
            return parts
    parts = [cm.open_loop(q) for q in poses]
    with _open_lock:
        _open_loops[key] = parts
        while len(_open_loops) > OPEN_LOOPS_KEPT:
            _open_loops.popitem(last=False)
    return parts


def with_flow_gain(stack: PoseStack, cm: CoupledModel) -> PoseStack:
    """``stack`` (built for a model differing from ``cm`` in its legs' flow direction only) with
    ``cm``'s legs' flow gains: the one block of A_p (or B_p, without valve dynamics) they enter,
    written as ``CoupledModel.pose_matrices`` writes it; everything else is shared."""
    st = cm.stewart
    a_p, b_p = stack.a_p.copy(), stack.b_p.copy()
    legs = []
    for k, old in enumerate(stack.legs):
        lp = cm.legs.operating_point(old.lengths_m, old.static_force_n, length_min_m=st.length_min_m,
                                     length_max_m=st.length_max_m)
        gain = np.diag(lp.stiffness_n_per_m / cm.legs.a1 * lp.velocity_gain)
        if cm.valve_dynamics:
            a_p[k, 12:18, 18:24] = gain
        else:
            b_p[k, 12:18] = gain
        legs.append(lp)
    return PoseStack(poses=stack.poses, a_p=a_p, b_p=b_p, law=stack.law, m=stack.m, j=stack.j, legs=tuple(legs),
                     d=stack.d)


def with_gains(stack: PoseStack, cm: CoupledModel) -> PoseStack:
    """``stack`` (built for a model differing from ``cm`` in its three-state gains only) with
    ``cm``'s law: the command rows written as ``CoupledModel.pose_matrices`` writes them from the
    open loop's q'' rows and J (and D(q), decoupled); the open loops themselves are shared."""
    a, j = stack.a_p, stack.j
    qq, qv, qp = a[:, 6:12, 0:6], a[:, 6:12, 6:12], a[:, 6:12, 12:18]
    ka, kv, kd = cm.k_af[None, :, None], cm.k_vf[None, :, None], cm.k_df[None, :, None]
    law = np.zeros((a.shape[0], 6, a.shape[-1]))
    law[:, :, 0:6] = -kd * j - ka * (j @ qq)
    law[:, :, 6:12] = -kv * j - ka * (j @ qv)
    law[:, :, 12:18] = -ka * (j @ qp)
    if cm.decoupling is not None:
        d = stack.d
        law = d @ law
        law[:, :, 6:12] += (np.eye(6) - d) @ j * cm.decoupling.inv_k_sh
    return PoseStack(poses=stack.poses, a_p=stack.a_p, b_p=stack.b_p, law=law, m=stack.m, j=stack.j, legs=stack.legs,
                     d=stack.d)


def analyse_workspace(plant: Plant, gains, *, cylinder_model: str = "asymmetric", compensated: bool | None = None,
                      valve_dynamics: bool = True, offsets: Array | None = None,
                      model: CoupledModel | None = None, sampled=None, stack: PoseStack | None = None) -> WorkspaceResult:
    """The coupled loop at every pose of ``plant.workspace``'s grid (or of ``offsets`` from home,
    n x 6), with ``gains`` = (k_df, k_vf, k_af) (floats, or six values each). ``sampled`` =
    (observer matrices, period) also computes the runtime's sampled loop with its leg-state
    observer (``dynamics.sampled``) at every pose. ``stack``: the model's open loops at those
    poses if already built (:func:`pose_stack`, :func:`with_flow_gain`); the result keeps the
    stack it used (``WorkspaceResult.stack``)."""
    cm = model or CoupledModel(plant, gains, cylinder_model=cylinder_model, compensated=compensated,
                               valve_dynamics=valve_dynamics)
    st = cm.stewart
    offs = plant.workspace.offsets() if offsets is None else np.atleast_2d(np.asarray(offsets, dtype=float))
    # every pose's open loop once (A_p, B_p, the law, M, J, the legs, D), then the continuous and
    # the sampled closed loops of all poses as stacks: one batched eigenproblem each
    if stack is None:
        stack = pose_stack(cm, st.home + offs)
    a_p, b_p, law, d_all = stack.a_p, stack.b_p, stack.law, stack.d
    poles_all = eigvals_stack(a_p + b_p @ law)
    samp = [None] * len(offs)
    if sampled is not None:
        from .sampled import _result, sampled_matrices

        obs, dt, *delay = sampled                      # (observer, period[, compute delay in ticks])
        delay_ticks = delay[0] if delay else 0
        big = sampled_matrices(cm, a_p, b_p, stack.j, d_all, obs, dt, delay_ticks=delay_ticks)
        zs = eigvals_stack(big)
        samp = [_result(z, dt) for z in zs]
        if delay_ticks == 0:                           # the loop the noise paths share
            stack = replace(stack, sampled=big, sampled_z=zs)
    m_design = plant.cylinder.load_mass_kg
    # the platform's own figures, one stacked eigenproblem each: modal masses eig(J^-T M J^-1),
    # the lowest undamped platform mode on the leg stiffness eig(M^-1 J^T K J)
    m_all, j_all = stack.m, stack.j
    k_all = np.array([legs.stiffness_n_per_m for legs in stack.legs])
    ji = np.linalg.inv(j_all)
    ml = np.swapaxes(ji, -1, -2) @ m_all @ ji
    modal_all = np.linalg.eigvalsh(0.5 * (ml + np.swapaxes(ml, -1, -2)))
    kq = np.swapaxes(j_all, -1, -2) @ (k_all[:, :, None] * j_all)
    w2_all = np.linalg.eigvals(np.linalg.solve(m_all, kq)).real
    records = []
    for pose, legs, modal, w2, poles, sl in zip(stack.poses, stack.legs, modal_all, w2_all, poles_all, samp):
        lengths = legs.lengths_m
        margin = float(min(np.min(lengths - st.length_min_m), np.min(st.length_max_m - lengths)))
        mag = np.maximum(np.abs(poles), 1e-300)
        worst = complex(poles[int(np.argmin(-poles.real / mag))])
        records.append(PoseRecord(
            pose=pose, leg_lengths_m=lengths, leg_stiffness_n_per_m=legs.stiffness_n_per_m,
            omega_h_rad_s=np.sqrt(legs.stiffness_n_per_m / m_design), load_pressure_ratio=legs.load_pressure_ratio,
            modal_masses_kg=modal, lowest_platform_frequency_rad_s=float(math.sqrt(max(float(np.min(w2)), 0.0))),
            least_damping=least_damping(poles), max_real_part_rad_s=float(np.max(poles.real)),
            worst_pole=worst, stroke_margin_m=margin,
            sampled_least_damping=None if sl is None else sl.least_damping,
            sampled_radius=None if sl is None else sl.radius,
            sampled_worst_pole=None if sl is None else complex(
                sl.s_poles[int(np.argmin(-sl.s_poles.real / np.maximum(np.abs(sl.s_poles), 1e-300)))]),
            sampled_decay_rate_rad_s=None if sl is None else sl.decay_rate_rad_s))
    return WorkspaceResult(plant=plant, gains=(cm.k_df, cm.k_vf, cm.k_af), cylinder_model=cm.legs.cylinder_model,
                           compensated=cm.legs.compensated, valve_dynamics=cm.valve_dynamics,
                           records=tuple(records), required_min_damping=plant.workspace.min_coupled_damping,
                           required_min_decay_rate_rad_s=required_decay_rate_rad_s(plant),
                           offsets=offs, decoupling="none" if cm.decoupling is None else "leg-space-mass",
                           decoupling_peak_entry=1.0 if d_all is None else float(np.max(np.abs(d_all))),
                           stack=stack)


def describe_offset(offset) -> str:
    """A pose offset from home as 'x +50 mm, y -100 mm, ..., yaw +3.0 deg' (zeros left out)."""
    parts = [f"{n} {v * 1e3:+.0f} mm" for n, v in zip("xyz", offset[:3]) if abs(v) > 1e-12]
    parts += [f"{n} {math.degrees(v):+.1f} deg" for n, v in zip(("roll", "pitch", "yaw"), offset[3:]) if abs(v) > 1e-12]
    return ", ".join(parts) if parts else "home"


def prove_workspace(plant: Plant, gains, *, compensated: bool, decoupling: str, omega_h_rad_s: float,
                    zeta_h: float, k_sh: float, observer_pole: float) -> WorkspaceResult:
    """The coupled proof of one per-leg design as the runtime runs it: single-rod legs, the
    valve's dynamics, the flow compensation ``compensated``, the leg law ``decoupling`` ('none' or
    'leg-space-mass', D(q) for the per-leg design omega_h / k_sh) and the servo-rate loop with the
    leg observer of pole ``observer_pole`` (a gain file's ``[hydraulic]`` one), with
    ``[workspace] compute_delay_ticks`` of compute delay, over ``plant.workspace``'s grid.

    place-poles, design and check-gains ask for the same proof of the same design; it is a pure
    function of its arguments (a frozen :class:`~umbilical_design.plant.file.Plant` and floats), so the
    last few results are kept by value (equal arguments, the same result object: do not modify it).
    """
    k = tuple(tuple(np.broadcast_to(np.asarray(g, dtype=float), (6,)).tolist()) for g in gains)
    return _prove_workspace(plant, k, bool(compensated), str(decoupling), float(omega_h_rad_s), float(zeta_h),
                            float(k_sh), float(observer_pole))


@functools.lru_cache(maxsize=8)
def _prove_workspace(plant: Plant, gains: tuple, compensated: bool, decoupling: str, omega_h_rad_s: float,
                     zeta_h: float, k_sh: float, observer_pole: float) -> WorkspaceResult:
    dec = (LegSpaceDecoupling(plant, omega_nom_rad_s=omega_h_rad_s, k_sh=k_sh)
           if decoupling == "leg-space-mass" else None)
    model = CoupledModel(plant, tuple(np.array(g) for g in gains), cylinder_model="asymmetric",
                         compensated=compensated, valve_dynamics=True, decoupling=dec)
    return analyse_workspace(plant, (model.k_df, model.k_vf, model.k_af), model=model,
                             sampled=(*runtime_sampling(omega_h_rad_s, zeta_h, k_sh, plant, observer_pole),
                                      plant.workspace.compute_delay_ticks))
