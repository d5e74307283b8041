"""The leg observer's pole is one value, the gain file's [hydraulic] observer_pole: the design
writes it (the plant's [runtime] value unless told another), the file keeps it, and the
runtime's config, its JSON document and the C export's config vector all carry that one value
(and the observer gain it places) -- not the [runtime] copy's, which a test pole here differs from."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.app.export.c_core import config_values as c_config
from umbilical_design.design.coupled.sampled import observer_matrices
from umbilical_design.design.servo.place import OmegaRequest, run_place_poles
from umbilical_design.design.servo.section import hydraulic_section_from_design
from umbilical_design.gainfile.file import load_gainfile, parse_gainfile_bytes
from umbilical_design.laws.hydraulic.observer import observer_coefficients, sampled_loop
from umbilical_design.plant.file import load_plant
from umbilical_design.runtime import RuntimeConfig
from umbilical_design.runtime.config_json import document, document_text, read_document

from tests.conftest import REPO

POLE = 0.6
"""A pole other than the shipped rig's 0.65 ([runtime] observer_pole)."""


@pytest.fixture(scope="module")
def place():
    return run_place_poles(load_plant(None), OmegaRequest())


def test_the_design_writes_the_plants_pole_unless_given_one(place):
    plant = place.loaded.plant
    assert hydraulic_section_from_design(place.design, plant).observer_pole == plant.runtime.observer_pole == 0.65
    assert hydraulic_section_from_design(place.design, plant, observer_pole=POLE).observer_pole == POLE
    shipped = load_gainfile(REPO / "examples" / "gains.toml")
    assert shipped.hydraulic.observer_pole == shipped.plant.runtime.observer_pole      # design --nominal's file


def test_one_pole_from_the_file_to_the_json_and_the_c_config(place):
    shipped = load_gainfile(REPO / "examples" / "gains.toml")
    h = hydraulic_section_from_design(place.design, shipped.plant, observer_pole=POLE)
    gf = parse_gainfile_bytes(dataclasses.replace(shipped, sections={**shipped.sections, "hydraulic": h})
                              .dumps().encode())
    assert gf.hydraulic.observer_pole == POLE and gf.runtime.observer_pole == 0.65
    cfg = RuntimeConfig.from_gain_file(gf)
    assert cfg.observer_pole == POLE
    loop = sampled_loop(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af, cfg.servo_period_s, POLE)
    assert cfg.observer_coefficients == tuple(observer_coefficients(loop))
    assert loop.observer_radius == pytest.approx(POLE, abs=1e-4)     # a triple pole: eigvals spread ~eps^(1/3)
    # the gain the coefficients end with is the one the coupled proof places (hydraulic.observer)
    _, _, gain = observer_matrices(h.omega_h_rad_s, h.zeta_h, h.k_sh, cfg.servo_period_s, POLE)
    np.testing.assert_allclose(cfg.observer_coefficients[-3:], gain, rtol=1e-12)
    back = read_document(document_text(document(cfg, package_version="test", gain_file_sha256="0" * 64,
                                                plant_sha256="0" * 64, checks=["sections.complete"]))).config
    assert back.observer_pole == POLE and back.observer_coefficients == cfg.observer_coefficients
    assert c_config(back)["observer"] == tuple(float(v) for v in cfg.observer_coefficients)
    shipped_cfg = RuntimeConfig.from_gain_file(shipped)
    assert shipped_cfg.observer_pole == 0.65 and shipped_cfg.observer_coefficients != cfg.observer_coefficients


def test_a_schema_3_file_is_refused_in_one_line():
    from umbilical_design.core.errors import GainFileError

    text = (REPO / "examples" / "gains.toml").read_text().replace('schema = "umbilical-gains/4"',
                                                                  'schema = "umbilical-gains/3"', 1)
    with pytest.raises(GainFileError) as exc:
        parse_gainfile_bytes(text.encode())
    msg = str(exc.value)
    assert "\n" not in msg and "[hydraulic] observer_pole" in msg and "rerun `umbilical-design design`" in msg
