"""Linear servo model: omega_h (eq. 26 and single-rod), zeta_h (eq. 27), k_sh, eqs. 25 and 29-34."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.design.servo.flow_gain import placed_servo_model
from umbilical_design.laws.hydraulic import servo as sv
from umbilical_design.laws.hydraulic.valve import ValveModel


def test_symmetric_omega_h_closed_form(plant):
    s = placed_servo_model(plant, cylinder_model="symmetric")
    c = plant.cylinder
    v1, v2 = sv.chamber_volumes_m3(plant, c.design_position_m)
    # eq. 26: omega_h = sqrt(4 beta A^2 / (V_t m))
    expected = math.sqrt(4 * plant.fluid.bulk_modulus_pa * c.cap_area_m2**2 / ((v1 + v2) * c.load_mass_kg))
    assert s.omega_h_rad_s == pytest.approx(expected, rel=1e-12)
    assert s.total_volume_m3 == pytest.approx(
        c.dead_volume_cap_m3 + c.dead_volume_rod_m3 + (c.cap_area_m2 + c.rod_side_area_m2) * c.design_position_m, rel=1e-12)


def test_asymmetric_reduces_to_eq26_for_equal_areas_and_volumes():
    beta, a, v, m = 7e8, 1.2e-3, 3e-4, 80.0
    assert sv.omega_h_asymmetric(beta, a, a, v, v, m) == pytest.approx(
        sv.omega_h_symmetric(beta, a, 2 * v, m), rel=1e-12)


def test_asymmetric_omega_h_for_single_rod(plant):
    s = placed_servo_model(plant, cylinder_model="asymmetric")
    c = plant.cylinder
    v1, v2 = sv.chamber_volumes_m3(plant, c.design_position_m)
    expected = math.sqrt(plant.fluid.bulk_modulus_pa / c.load_mass_kg
                         * (c.cap_area_m2**2 / v1 + c.rod_side_area_m2**2 / v2))
    assert s.omega_h_rad_s == pytest.approx(expected, rel=1e-12)
    assert s.cylinder_model == "asymmetric"
    # the single-rod cylinder is softer than eq. 26 claims (A2 = 0.51 A1)
    assert s.omega_h_rad_s < placed_servo_model(plant, cylinder_model="symmetric").omega_h_rad_s


def test_zeta_h_is_eq27_without_friction(plant):
    cyl = dataclasses.replace(plant.cylinder, viscous_friction_n_s_per_m=0.0)
    p = plant.replace(cylinder=cyl)
    s = placed_servo_model(p, cylinder_model="symmetric", compensated=False)
    k_ce = p.valve.flow_pressure_coefficient_m3_per_s_pa + cyl.internal_leakage_m3_per_s_pa \
        + 0.5 * cyl.external_leakage_m3_per_s_pa
    assert s.flow_pressure_coefficient == pytest.approx(k_ce, rel=1e-12)
    assert s.zeta_h == pytest.approx(sv.zeta_h_eq27(k_ce, cyl.cap_area_m2, p.fluid.bulk_modulus_pa,
                                                    cyl.load_mass_kg, s.total_volume_m3), rel=1e-12)


def test_compensation_removes_kc(plant):
    on = placed_servo_model(plant, compensated=True)
    off = placed_servo_model(plant, compensated=False)
    assert on.flow_pressure_coefficient == pytest.approx(
        plant.cylinder.internal_leakage_m3_per_s_pa + 0.5 * plant.cylinder.external_leakage_m3_per_s_pa)
    assert off.flow_pressure_coefficient - on.flow_pressure_coefficient == pytest.approx(
        plant.valve.flow_pressure_coefficient_m3_per_s_pa, rel=1e-12)
    assert on.zeta_h < off.zeta_h
    # zeta_h = k_ce m omega_h / (2 A^2) + B_p / (2 m omega_h) (eq. 27 with the viscous friction);
    # the rig file's k_c puts the uncompensated valve at the paper's 0.15 for a 100 kg leg, so
    # zeta_h grows as about sqrt(m_l) from there
    c = plant.cylinder
    m, w, a = c.load_mass_kg, off.omega_h_rad_s, off.area_m2
    closed = off.flow_pressure_coefficient * m * w / (2 * a * a) + c.viscous_friction_n_s_per_m / (2 * m * w)
    assert off.zeta_h == pytest.approx(closed, rel=1e-12)
    assert off.zeta_h >= 0.15
    assert on.omega_h_rad_s == off.omega_h_rad_s
    # the single-rod flow gain the design takes: compensation lifts a land's factor to at least 1
    assert on.k_sh >= off.k_sh


def test_k_sh(plant):
    s = placed_servo_model(plant, flow_gain="no-load")
    v = ValveModel.from_plant(plant)
    # k_sh = k_sv k_q / A, with k_q = C_d w sqrt(p_s/rho)
    kq = v.discharge_coefficient * v.area_gradient_m * math.sqrt(plant.supply.supply_pressure_pa / plant.fluid.density_kg_per_m3)
    assert s.k_sh == pytest.approx(plant.valve.spool_stroke_m / plant.valve.input_max_v * kq / plant.cylinder.cap_area_m2, rel=1e-12)


def test_python_control_objects_agree(plant):
    s = placed_servo_model(plant)
    tf = s.open_loop_tf()
    ss = s.state_space()
    w = np.geomspace(1, 5000, 40)
    # eq. 25 and eqs. 29-34 describe the same system
    w_h, z = s.omega_h_rad_s, s.zeta_h
    expected = s.k_sh / (1j * w * ((1j * w) ** 2 / w_h**2 + 2 * z * 1j * w / w_h + 1))
    np.testing.assert_allclose(tf(1j * w), expected, rtol=1e-10)
    np.testing.assert_allclose(ss(1j * w).ravel(), expected, rtol=1e-10)
