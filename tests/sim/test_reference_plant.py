"""The reference docking plant (sim.reference_plant) is the docking plant's cross-check: where
their models coincide the two give the same motion, to a stated tolerance."""

from __future__ import annotations

import dataclasses

import numpy as np

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.sim.port import StaticPort
from umbilical_design.sim.reference_plant import ReferencePlant
from umbilical_design.sim.world import DockingWorld

from tests.conftest import REPO


def test_the_docking_world_and_the_reference_plant_agree_for_a_symmetric_cylinder(plant):
    """The docking plant (sim.world.DockingWorld: chamber pressures, CasADi) against its
    cross-check (sim.reference_plant.ReferencePlant: load pressure, numpy, eq. 21 with K(l) from
    the same chambers) where their models coincide: a symmetric cylinder (rod 0.1 mm, so A1 = A2),
    no Coulomb friction, no laminar region, no external leakage, no contact. The same 0.05 V step
    on one valve from rest moves every leg the same to 1e-4 of the motion over 0.1 s (measured
    1.4e-5: the reference holds M(q), J(q) and K(l) over each 2 ms tick and integrates the spool
    by RK4, the world evaluates them at every stage and the spool exactly). (For the real
    single-rod cylinder the chamber model extends ~1.4 times faster than the p_L model, whose
    q_L = A1 l' ignores that A2 < A1.)"""
    sym = plant.replace(docking=dataclasses.replace(plant.docking, coulomb_friction_n=0.0, valve_laminar_drop_pa=0.0),
                        cylinder=dataclasses.replace(plant.cylinder, rod_diameter_m=1e-4,
                                                     external_leakage_m3_per_s_pa=0.0))
    g = dataclasses.replace(load_gainfile(REPO / "examples" / "gains.toml"), plant=sym)
    world = DockingWorld(sym, g, port=StaticPort((5.0, 0, 0, 0, 0, 0)))
    other = ReferencePlant(gains=g, port_m=np.array([5.0, 0.0, 0.0]))
    du = np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0])
    u_w, u_o = world.hold_command() + du, other.x[18:24] + du
    l0 = world.stewart.inverse(world.stewart.home)
    a, b = [], []
    for _ in range(50):
        world.step(u_w)
        other.step(u_o)
        a.append(world.truth().leg_lengths_m - l0)
        b.append(other.stewart.inverse(other.x[:6]) - l0)
    a, b = np.array(a), np.array(b)
    assert np.max(np.abs(a)) > 1e-4                                 # it moved (0.17 mm)
    assert np.max(np.abs(a - b)) < 1e-4 * np.max(np.abs(a))
