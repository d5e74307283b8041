"""The files generated from the declarations: ``docs/plant-reference.md`` and the JSON Schemas of
the plant and gain files shipped in the package (``data/schema/``). ``python -m
umbilical_design.app.generated`` rewrites them in a source checkout; the tests fail when a
committed one differs from what :func:`generated_files` gives."""

from __future__ import annotations

import json
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]
SCHEMA_DIR = "data/schema"
PLANT_SCHEMA_FILE = f"{SCHEMA_DIR}/plant.schema.json"
GAINFILE_SCHEMA_FILE = f"{SCHEMA_DIR}/gainfile.schema.json"
REFERENCE_DOC = "docs/plant-reference.md"


def _json(doc: dict) -> bytes:
    return (json.dumps(doc, indent=2, ensure_ascii=False) + "\n").encode("utf-8")


def generated_files() -> dict[str, bytes]:
    """Each generated file's path (package-relative for the schemas, repository-relative for the
    reference page) and its bytes."""
    from ..gainfile.json_schema import gainfile_json_schema
    from ..plant.json_schema import plant_json_schema
    from ..plant.reference import reference_markdown

    return {PLANT_SCHEMA_FILE: _json(plant_json_schema()),
            GAINFILE_SCHEMA_FILE: _json(gainfile_json_schema()),
            REFERENCE_DOC: (reference_markdown() + "\n").encode("utf-8")}


def target(name: str) -> Path:
    """Where a generated file lives in this checkout."""
    return (PACKAGE.parent / name) if name.startswith("docs/") else (PACKAGE / name)


def main() -> None:
    from ..core.atomic import write_bytes_atomic

    for name, data in generated_files().items():
        path = target(name)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_bytes_atomic(path, data)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
