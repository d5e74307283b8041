"""The generated C core's refresh of D(q) and the Cartesian impedance's ``DOCK`` force sample,
each evaluated once on CasADi scalars through the functions the Python runtime steps:

- ``ud_refresh_core`` (``ConfiguredDecoupling.refresh``): J(q) and the leg lengths
  (``platform.stewart.leg_jacobian_rows``, the joints symbolic), the body's M(q), the cylinders'
  K_i and D = w_nom^2 K_h^-1 sym(J^-T M J^-1) (``platform.decoupling_refresh``), then D^-1;
  CasADi's symbolic inverses stand for numpy's LAPACK ones (the same matrices to rounding);
- ``ud_impedance_core`` (``CartesianImpedance.step`` docking): the force limit, the search and
  the origin, the estimator's step (``impedance.adaptive``) and eq. 80's rate-limited set point,
  y and z the engaged admittance in the chamfers or the bores, the six filters
  (``runtime.cartesian_step``).

The other modes of the force loop (``FOLLOW``, ``RELAX``, ``WITHDRAW``: the latch's and the
withdrawal's set points, the hand-over from the undock) stay in the host with the phase machine
that switches them, as do the engagement's origin (``ud_impedance_engage`` only copies the host's
reference into the filters) and the refresh's schedule (every ``REFRESH_TICKS`` servo ticks, when
the pose moved more than ``REFRESH_MOVE``).
"""

from __future__ import annotations

from types import SimpleNamespace

__all__ = ["IMPEDANCE_STATE", "impedance_function", "impedance_values", "refresh_function", "refresh_values"]

IMPEDANCE_STATE: tuple[tuple[str, int], ...] = (
    ("xc", 6), ("vc", 6), ("x_d", 6), ("v_d", 6), ("origin", 1), ("f_used", 6), ("u", 3), ("u_r", 3))
"""The impedance's working state in the generated function's vector, in order (doubles)."""


def refresh_values(dec) -> dict[str, tuple[float, ...]]:
    """The refresh's numbers from a :class:`~umbilical_design.runtime.legs.ConfiguredDecoupling`
    (the floats its refresh multiplies by)."""
    return dec.refresh_numbers


def impedance_values(imp) -> dict[str, tuple[float, ...]]:
    """The ``DOCK`` step's numbers from a :class:`~umbilical_design.runtime.cartesian.CartesianImpedance`
    (without the engaged admittance: its filters zero, ``latched`` 0)."""
    latched = imp.latched_filters is not None
    zero = (0.0,) * 6
    return {
        "impedance_filters": tuple(float(v) for f in imp.filters for v in f),
        "chamfer_filters": tuple(float(v) for f in (imp.chamfer_filters if latched else (zero,) * 3) for v in f),
        "latched_filters": tuple(float(v) for f in (imp.latched_filters if latched else (zero,) * 3) for v in f),
        "impedance_k_d": imp.k_d, "impedance_b_d": imp.b_d, "impedance_f_r": imp.f_r,
        "latched_b_f": tuple(imp.b_f), "latched_b_h": tuple(imp.b_h), "u_gain": (float(imp.u_gain),),
        "u_r_gain": (float(imp.u_r_gain),), "latched": (1.0 if latched else 0.0,),
        "force_limit_n": (float(imp.force_limit),), "search_speed_m_s": (float(imp.search_speed),),
        "search_gate_n": (float(imp.gate),), "insertion_force_n": (float(imp.insert_force),),
        "bore_gap_m": (float(imp.bore_gap),), "set_point_speed_m_s": (float(imp.set_point_speed),),
    }


def refresh_function(p, at):
    """The CasADi function of the refresh: (config, pose [m, rad]) -> D, D^-1 (36 each, row by row)."""
    import casadi as ca

    from ...core.casadi_ops import CASADI_OPS as ops
    from ...laws.platform.decoupling_refresh import body_mass_entries, cylinder_stiffness, decoupling_of
    from ...laws.platform.stewart import leg_jacobian_rows
    from .c_config import REFRESH

    q = ca.SX.sym("pose", 6)
    qs = [q[i] for i in range(6)]
    jt = at["stewart_joints_m"]
    legs = [(tuple(jt[6 * i:6 * i + 3]), tuple(jt[6 * i + 3:6 * i + 6])) for i in range(6)]
    lengths = [0.0] * 6
    j = _matrix(leg_jacobian_rows(qs, legs, lengths, ops))
    e = body_mass_entries(qs, at["body"], ops)
    mm = _matrix([e[6 * i:6 * i + 6] for i in range(6)])
    k = ca.vertcat(*cylinder_stiffness(lengths, at["cylinder"], at["leg_length_min_m"][0], ops))
    d = decoupling_of(j, mm, k, at["omega_nom_sq"][0], at["body"][1], ops)
    d_inv = ops.inv(d)
    return ca.Function(REFRESH, [p, q], [ca.vec(d.T), ca.vec(d_inv.T)], ["config", "pose"], ["d", "d_inv"])


def _matrix(rows):
    import casadi as ca

    return ca.vertcat(*[ca.horzcat(*r) for r in rows])


def impedance_function(p, at):
    """The CasADi function of one ``DOCK`` force sample. Inputs: the config vector, the
    impedance's state (:data:`IMPEDANCE_STATE`), the estimates (k_e~, k_e~ x_e~), the force
    sample (6) [N, N m], (pose x, port x, port y, port z) [m], the rotations' set points (3)
    [rad], the port's tracked speed (3) [m/s]. Outputs: the next state and estimates."""
    import casadi as ca

    from ...core.casadi_ops import CASADI_OPS as ops
    from ...laws.impedance.adaptive import adaptive_update, desired_position
    from ...laws.impedance.target import ImpedanceFilter
    from ...runtime.cartesian_step import dock_set_point, drive_force, impedance_axes, in_chamfers, other_set_points
    from .c_config import IMPEDANCE

    one = {name: v[0] for name, v in at.items() if len(v) == 1}

    def filters(name, n):
        v = at[name]
        return tuple(ImpedanceFilter(*v[6 * i:6 * i + 6]) for i in range(n))

    c = SimpleNamespace(
        filters=filters("impedance_filters", 6), chamfer_filters=filters("chamfer_filters", 3),
        latched_filters=filters("latched_filters", 3), k_d=at["impedance_k_d"], b_d=at["impedance_b_d"],
        f_r=at["impedance_f_r"], b_f=at["latched_b_f"], b_h=at["latched_b_h"], u_gain=one["u_gain"],
        u_r_gain=one["u_r_gain"], force_limit=one["force_limit_n"], search_speed=one["search_speed_m_s"],
        gate=one["search_gate_n"], insert_force=one["insertion_force_n"], bore_gap=one["bore_gap_m"],
        set_point_speed=one["set_point_speed_m_s"], dt=one["force_period_s"])
    width = sum(n for _, n in IMPEDANCE_STATE)
    sym = {"state": ca.SX.sym("state", width), "estimate": ca.SX.sym("estimate", 2), "force": ca.SX.sym("force", 6),
           "positions": ca.SX.sym("positions", 4), "orientation": ca.SX.sym("orientation", 3),
           "port_speed": ca.SX.sym("port_speed", 3)}
    col = {name: [v[i] for i in range(v.shape[0])] for name, v in sym.items()}
    s, k = SimpleNamespace(), 0
    for name, n in IMPEDANCE_STATE:
        part = col["state"][k:k + n]
        setattr(s, name, part[0] if name == "origin" else list(part))
        k += n
    est = {}

    def estimate(x, f):
        est["k"], est["kx"] = kk, kx = adaptive_update(
            col["estimate"][0], col["estimate"][1], x, f, one["force_period_s"], one["adaptive_gamma1"],
            one["adaptive_gamma2"], one["adaptive_stiffness_min_n_per_m"], one["adaptive_stiffness_max_n_per_m"],
            one["adaptive_contact_gate_n"], one["adaptive_freeze"], ops)
        return desired_position(kk, kx, one["desired_force_n"])

    pose_x, port_x, port_y, port_z = col["positions"]
    vx, vy, vz = col["port_speed"]
    force = drive_force(c, s, col["force"], ops)
    dock_set_point(c, s, force, pose_x, port_x, vx, estimate, ops)
    other_set_points(s, port_y, port_z, col["orientation"], vy, vz)
    impedance_axes(c, s, force, one["latched"] > 0.5, in_chamfers(c, port_x, pose_x, ops), 0.0, ca.SX(1), ops)
    out = [v for name, _ in IMPEDANCE_STATE for v in ([s.origin] if name == "origin" else getattr(s, name))]
    names = ["config", "state", "estimate", "force", "positions", "orientation", "port_speed"]
    return ca.Function(IMPEDANCE, [p] + [sym[n] for n in names[1:]],
                       [ca.vertcat(*out), ca.vertcat(est["k"], est["kx"])],
                       names, ["state_next", "estimate_next"])
