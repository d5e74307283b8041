"""The plant loader bounds the geometry by the rig's own size (``plant.reach``): every point the
platform carries, each laser and the port on its target within the platform's reach, the front
part in front of the force plate and lighter than the body."""

from __future__ import annotations

import math

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.core.errors import ParameterError
from umbilical_design.plant.file import load_plant, plant_from_dict
from umbilical_design.plant.reach import reach_m

from tests.conftest import REPO

SHIPPED_REACH_M = 1.617 + 0.50        # Table 1's extended leg + the shipped platform joint circle's radius

POINTS = [("vision", "camera_position_m"), ("body", "force_plate_m"), ("body", "front_cog_m"), ("body", "cog_m"),
          ("docking", "connector_face_m"), ("vision", "port_in_target_m")]


def test_the_reach_is_one_extended_leg_beyond_the_joint_circle():
    assert reach_m(load_plant().plant) == pytest.approx(SHIPPED_REACH_M, abs=1e-12)
    s5 = load_plant(REPO / "examples" / "section5" / "plant.toml").plant
    assert reach_m(s5) == pytest.approx(1.425 + 0.6, abs=1e-12)


@pytest.mark.parametrize("path", ["examples/plant.toml", "examples/section5/plant.toml",
                                  "examples/undecoupled/plant.toml"])
def test_the_shipped_plants_lie_within_their_reach(path):
    plant = load_plant(REPO / path).plant
    for section, key in POINTS:
        assert math.hypot(*getattr(getattr(plant, section), key)) < 0.25 * reach_m(plant), key


@pytest.mark.parametrize("section, key", POINTS)
def test_a_point_beyond_the_reach_is_refused_naming_the_field(plant_doc, section, key):
    # along the direction (1, 0, 0): just inside passes, just outside is refused
    plant_doc[section][key] = [SHIPPED_REACH_M * (1 - 1e-6), 0.0, 0.0]
    if key == "force_plate_m":
        plant_doc["body"]["front_cog_m"] = [SHIPPED_REACH_M * (1 - 1e-6), 0.0, 0.0]   # (still ahead of the plate)
    plant_from_dict(plant_doc)
    plant_doc[section][key] = [SHIPPED_REACH_M * (1 + 1e-6), 0.0, 0.0]
    with pytest.raises(ParameterError) as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == f"{section}.{key}" and "2.117 m" in str(exc.value) and "reach" in str(exc.value)


def test_a_laser_beyond_the_reach_is_refused(plant_doc):
    plant_doc["vision"]["laser_offsets_m"] = [0.05, 0.0, -0.025, 0.0433013, -2.2, -0.0433013]
    with pytest.raises(ParameterError, match="laser 3 at 2.2 m") as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == "vision.laser_offsets_m"


def test_the_front_part_stands_in_front_of_the_plate_and_is_part_of_the_body(plant_doc):
    plant_doc["body"]["front_cog_m"] = [0.19, 0.0, 0.0]              # behind the plate at x = 0.20 m
    with pytest.raises(ParameterError, match=r"x >= body.force_plate_m\[0\] = 0.2 m") as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == "body.front_cog_m"
    plant_doc["body"]["front_cog_m"] = [0.45, 0.0, 0.0]
    plant_doc["body"]["front_mass_kg"] = 600.0                       # the whole body
    with pytest.raises(ParameterError, match="must be below body.mass_kg = 600 kg") as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == "body.front_mass_kg"


def test_a_camera_a_kilometre_away_is_one_line_and_exit_2(plant_doc, write_plant):
    plant_doc["vision"]["camera_position_m"] = [1000.0, 0.0, 0.15]
    r = CliRunner().invoke(main, ["place-poles", "--plant", str(write_plant(plant_doc))])
    assert r.exit_code == 2, r.output
    line = r.output.strip()
    assert "\n" not in line and "Traceback" not in line
    assert "vision.camera_position_m = [1000.0, 0.0, 0.15]" in line and "within 2.117 m" in line
