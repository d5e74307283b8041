"""Writing gain files without destroying anything and without leaving them incoherent.

- :func:`check_gains_target`: before any computation, a ``--gains`` path must be absent or a
  gain file (never the ``--plant`` input, never a file of someone else's, such as
  ``pyproject.toml``), in a folder that exists and can be written.
- :func:`update_design_section`: write one section of a gain file. The sections others were
  proven against (``DEPENDS_ON``) are removed when it changes, and the result says which, so
  the command can tell the user what to rerun; the plant copies ``[limits]``, ``[rates]`` and
  ``[runtime]`` are filled in from the plant, so the step-by-step route (place-poles ->
  impedance-check -> simulate-adaptive, each with ``--gains``) ends in a complete file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.errors import GainFileError
from ..core.safe_input import InputRefused, loads_toml, read_regular_file
from ..core.tolerance import values_agree

DEPENDS_ON: dict[str, tuple[str, ...]] = {
    "impedance": ("hydraulic",),          # its contact verdicts ran with the [hydraulic] servo
    "adaptive": ("hydraulic", "impedance"),  # its proving run used that servo and the x-axis impedance
    "following": ("hydraulic", "impedance"),  # its verdicts judged that impedance
    # the docking run used every section (gainfile_docking): any change makes it stale
    "docking": ("hydraulic", "impedance", "adaptive", "following", "limits", "rates", "runtime"),
    # the validation sample ran the gains of every section the runtime runs (gainfile_certificate)
    "certificate": ("hydraulic", "impedance", "adaptive", "following", "limits", "rates", "runtime"),
}
"""Section -> the sections its stored proof was made with."""

PLANT_COPIES = ("limits", "rates", "runtime")
"""Sections that are copies of the plant file (check-gains holds them equal to it)."""

RERUN = {"impedance": "impedance-check --gains {path} --suggest --write",
         "adaptive": "simulate-adaptive --gains {path} --write",
         "following": "impedance-check --gains {path} --suggest --write",
         "docking": "simulate-docking --gains {path} --write",
         "certificate": "certify {path}"}


def dependents(name: str) -> list[str]:
    """Every section whose proof depends, directly or not, on section ``name`` (file order)."""
    out: list[str] = []
    changed = True
    while changed:
        changed = False
        for sec, needs in DEPENDS_ON.items():
            if sec not in out and (name in needs or any(n in out for n in needs)):
                out.append(sec)
                changed = True
    order = list(DEPENDS_ON)
    return sorted(out, key=order.index)


def _schema_of(path: Path) -> str | None:
    """The ``schema`` string of a TOML file (None when it has none or is not TOML)."""
    try:
        doc = loads_toml(read_regular_file(path))
    except InputRefused:
        return None
    schema = doc.get("schema")
    return schema if isinstance(schema, str) else None


def check_gains_target(path: str | Path, *, plant_path: str | Path | None = None) -> None:
    """Refuse, before any computation, a ``--gains`` path a write would destroy.

    Raises
    ------
    GainFileError
        ``path`` is the ``--plant`` input, exists but is not a regular gain file, or its
        folder is missing or not writable.
    """
    p = Path(path)
    if plant_path is not None and p.exists():
        try:
            same = os.path.samefile(p, plant_path)
        except OSError:
            same = False
        if same:
            raise GainFileError("--gains", str(p), "is the --plant input: a gain file is never written over the "
                                "plant file; give another path")
    if p.is_symlink() or p.exists():
        if not p.is_file():
            raise GainFileError("--gains", str(p), "exists and is not a regular file; give a gain-file path")
        schema = _schema_of(p)
        if schema is None or not schema.startswith("umbilical-gains/"):
            what = "a plant file" if schema and schema.startswith("umbilical-plant/") else "not a gain file"
            raise GainFileError("--gains", str(p), f"exists and is {what} (schema {schema!r}): refusing to "
                                "overwrite it; give a new path or an existing gain file")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise GainFileError("--gains", str(p), f"folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise GainFileError("--gains", str(p), f"folder {folder} is not writable")


def check_gains_source(path: str | Path | None, *, writing: bool) -> bool:
    """Whether a ``--gains`` file is to be read: it exists; or, when it does not, the command
    is going to write it (``writing``). A missing file that is only read is an error.

    Raises
    ------
    GainFileError
        ``path`` does not exist and the command does not write it.
    """
    if path is None:
        return False
    if Path(path).exists():
        return True
    if writing:
        return False
    raise GainFileError("--gains", str(path), "does not exist (to create a gain file, add --write, or run "
                        "place-poles --gains FILE or design first)")


@dataclass(frozen=True)
class UpdateResult:
    """The gain file written, the dependent sections removed and the plant copies added."""

    gainfile: Any
    removed: tuple[str, ...]
    added: tuple[str, ...]

    def messages(self, path: str | Path) -> list[str]:
        out = []
        if self.removed:
            secs = ", ".join(f"[{s}]" for s in self.removed)
            how = "; ".join("umbilical-design " + RERUN[s].format(path=path) for s in self.removed if s in RERUN)
            out.append(f"removed {secs} from {path}: proven against the section just replaced; rerun {how}")
        if self.added:
            out.append(f"wrote {', '.join(f'[{s}]' for s in self.added)} to {path} from the plant file")
        return out


def merge_section(old_sections: dict[str, Any], name: str, section: Any,
                  plant: Any) -> tuple[dict[str, Any], tuple[str, ...], tuple[str, ...]]:
    """The sections after writing ``section`` as ``name``: (sections, removed, added).

    A section that agrees with the stored one within :func:`~umbilical_design.core.tolerance.values_agree`
    (the recomputation on another machine moves only the last digits) is not a change: the
    stored section stays, byte for byte, and so do the sections proven against it.
    """
    sections = dict(old_sections)
    removed: list[str] = []
    old = sections.get(name)
    if old is not None and values_agree(old, section):
        section = old
    else:
        for dep in dependents(name):
            if dep in sections:
                del sections[dep]
                removed.append(dep)
    sections[name] = section
    added = []
    for copy_name in PLANT_COPIES:
        if copy_name not in sections:
            sections[copy_name] = getattr(plant, copy_name)
            added.append(copy_name)
    return sections, tuple(removed), tuple(added)
