"""The refresh's laws of D(q) (``laws.platform.decoupling_refresh``) against independent forms:
the body's mass matrix from its blocks plus m_leg J^T J against ``PlatformDynamics.mass_matrix``
(numpy, the E matrix and the Jacobian as arrays), D against ``LegSpaceDecoupling.matrix`` (the
plant's stiffness model), and the same laws on CasADi scalars against their floats (the generated
C core evaluates those)."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.core.ops import NUMPY_OPS
from umbilical_design.laws.platform.decoupling import LegSpaceDecoupling
from umbilical_design.laws.platform.decoupling_refresh import body_mass_entries, cylinder_stiffness, decoupling_of
from umbilical_design.laws.platform.rigid_body import PlatformDynamics
from umbilical_design.laws.platform.stewart import leg_jacobian_rows

REL = 1e-12
"""Agreement of two evaluations of the same matrix in different operation orders, relative to its
largest entry (both are rounding: ~1e-16 times a few hundred operations)."""


@pytest.fixture(scope="module")
def dyn(plant):
    return PlatformDynamics.from_plant(plant)


def _body(dyn):
    return (dyn.mass_kg, dyn.leg_mass_kg, *map(float, dyn.cog_m), *map(float, np.ravel(dyn.inertia)))


def _cylinder(plant):
    c, f = plant.cylinder, plant.fluid
    return (f.bulk_modulus_pa, c.cap_area_m2, c.rod_side_area_m2, c.dead_volume_cap_m3, c.dead_volume_rod_m3,
            c.stroke_m)


def _poses(dyn, n=200, seed=5):
    rng = np.random.default_rng(seed)
    home = dyn.stewart.home
    return [(home + np.r_[rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.2, 0.2, 3)]).tolist() for _ in range(n)]


def _close(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b))) <= REL * float(np.max(np.abs(b)))


def test_the_mass_matrix_from_its_blocks_is_eq_14s(dyn):
    legs = dyn.stewart._legs
    for q in _poses(dyn):
        rows = np.array(leg_jacobian_rows(q, legs, [0.0] * 6))
        mm = np.array(body_mass_entries(q, _body(dyn))).reshape(6, 6) + dyn.leg_mass_kg * rows.T @ rows
        assert _close(mm, dyn.mass_matrix(np.array(q)))


def test_d_is_the_plants_decoupling_matrix(plant, dyn):
    dec = LegSpaceDecoupling(plant, omega_nom_rad_s=278.0, k_sh=0.0375, dynamics=dyn)
    legs = dyn.stewart._legs
    for q in _poses(dyn, n=50):
        lengths = [0.0] * 6
        j = np.array(leg_jacobian_rows(q, legs, lengths))
        k = np.array(cylinder_stiffness(lengths, _cylinder(plant), dyn.stewart.length_min_m))[:, None]
        mm = np.array(body_mass_entries(q, _body(dyn))).reshape(6, 6)
        d = decoupling_of(j, mm, k, 278.0 ** 2, dyn.leg_mass_kg, NUMPY_OPS)
        assert _close(d, dec.matrix(np.array(q)))


def test_the_laws_on_casadi_scalars_are_their_floats(plant, dyn):
    import casadi as ca

    from umbilical_design.core.casadi_ops import CASADI_OPS

    q = ca.SX.sym("q", 6)
    qs = [q[i] for i in range(6)]
    lengths = [0.0] * 6
    j = ca.vertcat(*[ca.horzcat(*r) for r in leg_jacobian_rows(qs, dyn.stewart._legs, lengths, CASADI_OPS)])
    e = body_mass_entries(qs, _body(dyn), CASADI_OPS)
    mm = ca.vertcat(*[ca.horzcat(*e[6 * i:6 * i + 6]) for i in range(6)])
    k = ca.vertcat(*cylinder_stiffness(lengths, _cylinder(plant), dyn.stewart.length_min_m, CASADI_OPS))
    d = decoupling_of(j, mm, k, 278.0 ** 2, dyn.leg_mass_kg, CASADI_OPS)
    f = ca.Function("f", [q], [j, mm, k, d, CASADI_OPS.inv(d)])
    for pose in _poses(dyn, n=50):
        ls = [0.0] * 6
        jf = np.array(leg_jacobian_rows(pose, dyn.stewart._legs, ls))
        kf = np.array(cylinder_stiffness(ls, _cylinder(plant), dyn.stewart.length_min_m))[:, None]
        mf = np.array(body_mass_entries(pose, _body(dyn))).reshape(6, 6)
        df = decoupling_of(jf, mf, kf, 278.0 ** 2, dyn.leg_mass_kg, NUMPY_OPS)
        got = [np.array(v) for v in f(pose)]
        for a, b in zip(got, (jf, mf, kf, df, np.linalg.inv(df))):
            assert _close(a, b)
