"""Every gain-file field is re-verified, bounded by a stated criterion, or listed with the
reason it cannot be. The test walks every field of a designed file,
so a field added to the schema without a check fails here until it gets one (or a reason)."""

from __future__ import annotations

import copy

import pytest
import tomli_w

from umbilical_design.verify import BOUNDED, NOT_REVERIFIED, check_bytes


def _fields(node, prefix=""):
    """(dotted name, path) of every leaf; list elements one by one."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _fields(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(node, list):
        for i, _ in enumerate(node):
            yield f"{prefix}[{i}]", None
    else:
        yield prefix, None


def _listed(name: str, table: dict) -> str | None:
    bare = name.split("[")[0]
    for key, reason in table.items():
        if bare == key or bare.startswith(key + "."):
            return reason
    return None


def _path(name: str):
    out = []
    for part in name.split("."):
        if "[" in part:
            head, idx = part[:-1].split("[")
            out += [head, int(idx)]
        else:
            out.append(part)
    return out


def _mutants(value):
    if isinstance(value, bool):
        return [not value]
    if isinstance(value, (int, float)):
        return [value * 1.37 + (0.37 if value == 0 else 0.0)]
    if isinstance(value, str):
        return [value + "x", "hold" if value != "hold" else "retract", "asymmetric" if value != "asymmetric" else "symmetric"]
    raise AssertionError(value)


def _mutated(doc, name, value):
    d = copy.deepcopy(doc)
    node = d
    path = _path(name)
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return tomli_w.dumps(d).encode()


def _value(doc, name):
    node = doc
    for p in _path(name):
        node = node[p]
    return node


COUPLED_FIELDS = ("plant.body", "plant.workspace", "plant.design.decoupling", "hydraulic.decoupling")


def _coupled(name: str) -> bool:
    """The coupled proof (0.6 s a file) only for the fields it alone re-verifies."""
    return name.startswith(COUPLED_FIELDS)


def test_every_listed_field_exists_and_has_a_reason(docked):
    doc = docked[1]
    names = {n.split("[")[0] for n, _ in _fields(doc)}
    for table in (NOT_REVERIFIED, BOUNDED):
        for key, reason in table.items():
            assert reason.strip(), key
            assert any(n == key or n.startswith(key + ".") for n in names), f"stale entry {key}"


@pytest.mark.slow
def test_every_field_is_reverified_bounded_or_listed(docked, proof_scenario):
    """Unlisted fields: a change (x1.37, a flipped flag, another string) fails the file.
    BOUNDED fields: some change (x1e-3, x1e3 or the sign) fails it, i.e. the bound can bite.
    The file is a complete one, [docking] included (its fields are bound: verify.docking)."""
    doc = docked[1]
    unverified, unbounded = [], []
    for name, _ in _fields(doc):
        if name.startswith("schema") or _listed(name, NOT_REVERIFIED) is not None:
            continue
        value = _value(doc, name)
        if _listed(name, BOUNDED) is not None:
            if isinstance(value, (bool, str)):
                continue
            tries = [value * 1e-3, value * 1e3, -value if value else -1.0]
            if all(check_bytes(_mutated(doc, name, v), "m.toml", coupled=_coupled(name)).ok for v in tries):
                unbounded.append(name)
            continue
        if any(check_bytes(_mutated(doc, name, v), "m.toml", coupled=_coupled(name)).ok
               for v in _mutants(value)[:1 if not isinstance(value, str) else 3]):
            unverified.append(name)
    assert not unverified, f"fields a change of which passes check-gains (verify them or list them): {unverified}"
    assert not unbounded, f"BOUNDED fields no change of which fails: {unbounded}"


@pytest.mark.parametrize("name", ["adaptive.gamma1", "adaptive.gamma2", "adaptive.k_e_initial",
                                  "adaptive.contact_gate_n"])
def test_the_estimator_settings_are_bounded_by_name(name):
    assert name in BOUNDED and name not in NOT_REVERIFIED
