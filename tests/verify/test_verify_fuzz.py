"""Property tests: 10 000 mutated gain files -- never a traceback, never a pass unless only
fields check-gains does not re-verify (verify.NOT_REVERIFIED) were changed."""

from __future__ import annotations

import copy
import math
import tomllib

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from umbilical_design.verify import BOUNDED, NOT_REVERIFIED, check_bytes


def _leaves(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, prefix + (k,))
    elif isinstance(node, list) and node and not isinstance(node[0], dict):
        yield prefix, node
        for i, v in enumerate(node):
            yield prefix + (i,), v
    else:
        yield prefix, node


def _dotted(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _free(path) -> bool:
    name = _dotted([p for p in path if not isinstance(p, int)])
    return any(name == f or name.startswith(f + ".") for f in (*NOT_REVERIFIED, *BOUNDED))


def _get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def _put(doc, path, value, delete=False):
    node = _get(doc, path[:-1])
    if delete:
        if isinstance(node, list):
            node.pop(path[-1])
        else:
            del node[path[-1]]
    else:
        node[path[-1]] = value


ODD_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30), st.text(max_size=8),
    st.booleans(), st.lists(st.floats(-1e6, 1e6), max_size=8), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.sampled_from([0.0, -0.0, -1.0, 1e308, -1e308, 5e-324, 1e-300]))


@st.composite
def mutation(draw, leaves):
    kind = draw(st.sampled_from(["delete", "replace", "scale", "scale", "scale", "truncate", "garble", "huge", "nest"]))
    path = draw(st.sampled_from(leaves))
    if kind == "replace":
        return kind, path, draw(ODD_VALUES)
    if kind == "scale":
        return kind, path, draw(st.sampled_from([-1.0, 0.0, 0.5, 0.9, 0.999, 1.001, 1.1, 2.0, 10.0, 1e6, 1e-6]))
    if kind in ("truncate", "garble"):
        return kind, path, draw(st.floats(0.0, 1.0))
    return kind, path, None


def apply(doc, text, m):
    kind, path, arg = m
    if kind == "truncate":
        data = text.encode()[: int(arg * len(text))]
        try:  # cutting only trailing white space leaves a valid, identical file
            return data, tomllib.loads(data.decode())
        except (UnicodeDecodeError, tomllib.TOMLDecodeError):
            return data, None
    if kind == "garble":
        data = bytearray(text.encode())
        data[int(arg * (len(data) - 1))] = 0xFF
        return bytes(data), None
    if kind == "huge":
        return (text + "#" * 1_100_000).encode(), None
    doc = copy.deepcopy(doc)
    if kind == "delete":
        _put(doc, path, None, delete=True)
    elif kind == "nest":
        _put(doc, path, {"x": {"y": [1, 2]}})
    elif kind == "replace":
        _put(doc, path, arg)
    else:
        old = _get(doc, path)
        if isinstance(old, bool) or not isinstance(old, (int, float)):
            _put(doc, path, arg)
        else:
            _put(doc, path, old * arg if old != 0 else arg)
    try:
        return tomli_w.dumps(doc).encode(), doc
    except (TypeError, ValueError):  # a value TOML cannot hold (e.g. an int beyond 64 bits)
        return b"schema = [", None


@pytest.mark.slow
def test_ten_thousand_mutated_files(designed):
    path, doc = designed
    text = path.read_text()
    leaves = [p for p, _ in _leaves(doc) if p]

    @settings(max_examples=10_000, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(mutation(leaves))
    def prop(m):
        data, new_doc = apply(doc, text, m)
        # must not raise; without the coupled proof (0.6 s a file: 10 000 of them would take
        # hours), whose fields are BOUNDED and mutated with it in test_verify_fields; ``designed``
        # has no docking proof, accepted here (--allow-unproven) so that a pass says something
        report = check_bytes(data, "mutant.toml", coupled=False, require_docking=False)
        if report.ok:
            assert new_doc is not None, f"a damaged file passed: {m[0]}"
            changed = [p for p, v in _leaves(new_doc) if p and not _same(v, _safe_get(doc, p), p)]
            missing = [p for p, v in _leaves(doc) if p and _safe_get(new_doc, p) is _MISSING]
            bad = [p for p in changed + missing if not _free(p)]
            assert not bad, f"passed with re-verified field(s) changed: {[_dotted(p) for p in bad]} by {m}"

    prop()


_MISSING = object()


def _safe_get(doc, path):
    try:
        return _get(doc, path)
    except (KeyError, IndexError, TypeError):
        return _MISSING


def _same(a, b, path=()) -> bool:
    """Equal within what check-gains can tell apart: 1e-9 relative, and for computed evidence
    (not the plant's inputs) 1e-12 absolute, the round-off allowance of figures near zero."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) and not isinstance(b, bool):
        a, b = float(a), float(b)
        if a == b or (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-9 * max(abs(a), abs(b)):
            return True
        # dust: no physical change any check could see (the smallest real input, a leakage
        # coefficient, is ~1e-13 m^3/(s Pa); 0 -> 6e-232 of one passed, rightly)
        if abs(a - b) <= 1e-200:
            return True
        return path[:1] != ("plant",) and abs(a - b) <= 1e-12
    if isinstance(a, (list, dict)) or isinstance(b, (list, dict)):
        return True  # containers are compared through their leaves
    return a == b and type(a) is type(b)
