"""docs/plant-reference.md is what the declarations generate (fails when either drifts)."""

from __future__ import annotations

import dataclasses

from umbilical_design.plant import file as plant_mod
from umbilical_design.plant.reference import reference_markdown

from tests.conftest import REPO


def test_the_reference_page_matches_the_declarations():
    committed = (REPO / "docs" / "plant-reference.md").read_text(encoding="utf-8")
    assert committed == reference_markdown() + "\n", (
        "docs/plant-reference.md differs from the plant sections' declarations: "
        "run `python -m umbilical_design.app.generated` and commit the result")


def test_the_reference_lists_every_key_once_with_its_default():
    text = reference_markdown()
    for name, cls in plant_mod._SECTIONS.items():
        assert f"## [{name}]" in text
        for f in dataclasses.fields(cls):
            rows = [r for r in text.split(f"## [{name}]")[1].split("\n## ")[0].splitlines()
                    if r.startswith(f"| `{f.name}` |")]
            assert len(rows) == 1, f"{name}.{f.name}"
            assert "**required**" in rows[0] or "derived:" in rows[0] or "`: " in rows[0]
