"""``init``: write the starter plant file of a new rig (:mod:`umbilical_design.plant.starter`).

The file is written atomically (``core.atomic``), its folder created if missing; an existing
file is never replaced unless asked (``force``). What was written comes back as an
:class:`InitResult`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..core.atomic import write_bytes_atomic
from ..core.errors import ParameterError
from ..plant.file import parse_plant_bytes
from ..plant.starter import starter_counts, starter_text


@dataclass(frozen=True)
class InitResult:
    """A starter plant file written: where, and how many keys it sets of a complete file's."""

    path: Path
    keys_set: int
    keys_total: int
    replaced: bool

    def summary(self) -> str:
        what = "replaced" if self.replaced else "wrote"
        return (f"{what} {self.path}: the {self.keys_set} of {self.keys_total} plant keys a rig engineer must set "
                "(cylinder, supply, valve, rates, stewart, body), every one still the shipped rig's value; "
                "the loader fills the rest from their defaults (docs/plant-reference.md)")


def init_plant_file(out: str | Path, *, force: bool = False) -> InitResult:
    """Write the starter plant file to ``out``.

    Raises
    ------
    ParameterError
        ``--out`` is a folder, exists (without ``force``), or its folder cannot be made.
    WriteError
        The write failed (nothing is left half-written).
    """
    path = Path(out)
    if path.is_dir():
        raise ParameterError("--out", str(out), "is a folder; give the plant file's name (e.g. myrig/plant.toml)")
    existed = path.exists() or path.is_symlink()
    if existed and not force:
        raise ParameterError("--out", str(out), "exists; nothing written (give --force to replace it)")
    if existed and not path.is_file():
        raise ParameterError("--out", str(out), "is not a regular file; nothing written")
    text = starter_text()
    data = text.encode("utf-8")
    parse_plant_bytes(data, source="<starter>")   # the starter always loads (a programming error otherwise)
    parent = path.parent if str(path.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError("--out", str(out), f"its folder {parent} cannot be made ({exc.strerror or exc})") from None
    if not parent.is_dir():
        raise ParameterError("--out", str(out), f"{parent} is not a folder")
    write_bytes_atomic(path, data)
    keys_set, keys_total = starter_counts()
    return InitResult(path=path, keys_set=keys_set, keys_total=keys_total, replaced=existed)
