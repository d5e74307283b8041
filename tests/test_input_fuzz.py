"""Property tests over plant and gain files: 5 000 mutated files of each kind ->
never a traceback; every error is one line of bounded length, without raw control characters,
naming the key that was broken (or, for a file that is not TOML at all, the file)."""

from __future__ import annotations

import copy
import tomllib

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from umbilical_design.core.errors import MAX_LINE, GainFileError, ParameterError
from umbilical_design.gainfile.file import parse_gainfile_bytes
from umbilical_design.plant.file import parse_plant_bytes, shipped_plant_bytes

from tests.conftest import REPO

EXAMPLES = 5_000

VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**400, 10**400), st.text(max_size=12),
    st.booleans(), st.lists(st.floats(-1e6, 1e6), max_size=8),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.sampled_from([0.0, -0.0, -1.0, 1e308, -1e308, 5e-324, "\x1b[2J", "\u202e", "a" * 2000, [[[[1]]]]]))

GARBAGE = st.one_of(
    st.text(max_size=40),
    st.sampled_from(["[" * 3000, "{a = " * 2000, "x." * 5000 + "y = 1", "\x00", "\x1b[31m", '"""',
                     "= = =", "[[plant]]", "a = 1" + "0" * 5000, "\ud7ff", "\n[cylinder]\n"]))


def _leaves(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, prefix + (k,))
    elif isinstance(node, list):
        yield prefix, node
        for i, _ in enumerate(node):
            yield prefix + (i,), None
    else:
        yield prefix, node


@st.composite
def mutation(draw, leaves):
    kind = draw(st.sampled_from(["replace", "replace", "delete", "nest", "insert", "rename"]))
    path = draw(st.sampled_from(leaves))
    if kind == "replace":
        return kind, path, draw(VALUES)
    if kind == "insert":
        return kind, path, (draw(st.floats(0, 1)), draw(GARBAGE))
    if kind == "rename":
        return kind, path, draw(st.text(min_size=1, max_size=20))
    return kind, path, None


def _apply(doc, text, m):
    kind, path, arg = m
    if kind == "insert":
        at = int(arg[0] * len(text))
        return (text[:at] + arg[1] + text[at:]).encode("utf-8", "surrogatepass"), None
    d = copy.deepcopy(doc)
    node = d
    for p in path[:-1]:
        node = node[p]
    last = path[-1]
    if kind == "delete":
        node.pop(last)
    elif kind == "nest":
        node[last] = {"x": {"y": [1, 2]}}
    elif kind == "rename":
        if isinstance(node, list):
            node[last] = arg
        else:
            node[arg] = node.pop(last)
    else:
        node[last] = arg
    try:
        return tomli_w.dumps(d).encode(), path
    except (TypeError, ValueError):   # a value TOML cannot hold
        return b"rig = [", None


def _check_message(msg: str, path, source: str) -> None:
    assert "\n" not in msg and "\r" not in msg, msg
    assert len(msg) <= MAX_LINE, len(msg)
    assert not any(ord(ch) < 32 or ch in "\x7f\u202e" for ch in msg), repr(msg)
    if path is None:
        return
    names = [p for p in path if isinstance(p, str)]
    # the broken key, its table, or (a cross-field rule) the key it is compared with, by name
    assert any(n in msg for n in names) or msg.startswith(source), (path, msg)


def _run(doc, text, parse, error, source):
    leaves = [p for p, _ in _leaves(doc) if p]

    @settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(mutation(leaves))
    def prop(m):
        data, path = _apply(doc, text, m)
        try:
            parse(data)
        except error as exc:
            _check_message(str(exc), path, source)

    prop()


@pytest.mark.slow
def test_five_thousand_plant_files():
    text = shipped_plant_bytes().decode()
    _run(tomllib.loads(text), text, lambda b: parse_plant_bytes(b, source="p.toml"), ParameterError, "p.toml")


@pytest.mark.slow
def test_five_thousand_gain_files():
    text = (REPO / "examples" / "gains.toml").read_text()
    _run(tomllib.loads(text), text, lambda b: parse_gainfile_bytes(b, path="g.toml"), GainFileError, "g.toml")
