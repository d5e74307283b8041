"""How a recomputed number is compared with a stored one: the tolerances, stated once.

A gain file written on one machine is re-verified on another, where a different numpy, scipy or
BLAS changes the last digits of the same computation (about 1e-15 relative). No stored number is
therefore compared with ``==``: each comparison has a relative and an absolute tolerance, chosen by
how the stored number was produced (docs/files.md, "Tolerances"):

- :data:`REL_CLOSED_FORM`: the same closed form evaluated again (gains, poles, model constants);
- :data:`REL_NUMERICAL`: a numerical procedure run again (step-response figures, simulations);
- :func:`values_agree` applies :data:`REL_CLOSED_FORM` to whole gain-file sections, so rewriting a
  section whose numbers only moved in their last digits keeps the stored section and every
  section proven against it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields, is_dataclass
from typing import Any

REL_CLOSED_FORM = 1e-9
"""Relative tolerance of a number re-derived by the same closed form (1e6 x the last-digit drift)."""

REL_NUMERICAL = 1e-6
"""Relative tolerance of a figure re-derived by a numerical procedure (integration, search)."""


def close(a: float, b: float, rel: float, abs_: float = 0.0) -> bool:
    """|a - b| within ``rel`` relative or ``abs_`` absolute; never for a non-finite number."""
    if not (math.isfinite(a) and math.isfinite(b)):
        return False
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), abs_)


def _is_real(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _flat_magnitude(x: Any) -> float:
    """The largest finite |number| inside ``x`` (a sequence of numbers or nested sequences)."""
    if _is_real(x):
        return abs(float(x)) if math.isfinite(x) else 0.0
    if isinstance(x, (list, tuple)):
        return max((_flat_magnitude(v) for v in x), default=0.0)
    return 0.0


def values_agree(a: Any, b: Any, *, rel: float = REL_CLOSED_FORM, _scale: float = 0.0) -> bool:
    """Whether two stored values (numbers, strings, sequences, mappings, dataclasses) agree.

    Floats agree within ``rel`` of the larger magnitude; inside a sequence the magnitude is that
    of the sequence's largest element, so a pole's imaginary part of 0.0 and 1e-14 agree beside
    poles of 100 rad/s. Non-finite floats agree only with the same non-finite value; integers,
    booleans, strings and the structure itself must be equal.
    """
    if is_dataclass(a) and not isinstance(a, type):
        if type(a) is not type(b):
            return False
        return all(values_agree(getattr(a, f.name), getattr(b, f.name), rel=rel) for f in fields(a))
    if isinstance(a, Mapping):
        if not isinstance(b, Mapping) or set(a) != set(b):
            return False
        return all(values_agree(a[k], b[k], rel=rel) for k in a)
    if isinstance(a, (list, tuple)):
        if not isinstance(b, (list, tuple)) or len(a) != len(b):
            return False
        scale = max(_flat_magnitude(a), _flat_magnitude(b))
        return all(values_agree(x, y, rel=rel, _scale=scale) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        if not (_is_real(a) and _is_real(b)):
            return False
        fa, fb = float(a), float(b)
        if not (math.isfinite(fa) and math.isfinite(fb)):
            return fa == fb or (math.isnan(fa) and math.isnan(fb))
        return close(fa, fb, rel, rel * _scale)
    return type(a) is type(b) and a == b
