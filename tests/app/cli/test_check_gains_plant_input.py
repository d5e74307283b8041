"""check-gains --plant: a plant file that is not a valid plant file is unreadable input (exit 2,
one line naming the field), not a failed criterion, and it is refused before any check runs."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main

from tests.conftest import REPO

GAINS = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


@pytest.mark.parametrize("edit, words", [
    (lambda t: t + "\n[[[ torn\n", "is not valid TOML"),
    (lambda t: t.replace("stroke_m = 0.392", "stroke_m = -1.0", 1), "cylinder.stroke_m = -1"),
    (lambda t: t.replace("[cylinder]", "[cylinder]\nbore_colour = 3", 1), "bore_colour"),
])
def test_an_invalid_plant_file_is_exit_2_in_one_line(tmp_path, edit, words):
    text = PLANT.read_text()
    bad = tmp_path / "plant.toml"
    bad.write_text(edit(text))
    assert bad.read_text() != text
    r = CliRunner().invoke(main, ["check-gains", "--no-coupled", "--plant", str(bad), str(GAINS)])
    assert r.exit_code == 2, r.output
    assert words in r.output and len(r.output.strip().splitlines()) == 1, r.output
