"""Working-state structs: the fields of a part's mutable state, each with its unit and meaning as
metadata (the tables of ``docs/runtime.md``), and the part's attributes that read and write
them through its state object.

A part (a screen, a filter, an estimator) keeps its coefficients on itself and its working values
in one slotted dataclass, ``part.state``; whoever owns the part (the runtime controller) may hold
that object and hand it back -- a snapshot, a restore -- without knowing the part's internals.
"""

from __future__ import annotations

from dataclasses import field, fields

__all__ = ["delegate", "state_field", "state_rows"]


def state_field(unit: str, doc: str, default=None, factory=None):
    """A dataclass field with its ``unit`` and ``doc`` (its meaning) as metadata; ``factory``
    for a mutable default (a list)."""
    meta = {"unit": unit, "doc": doc}
    if factory is not None:
        return field(default_factory=factory, metadata=meta)
    return field(default=default, metadata=meta)


def state_rows(cls) -> list[tuple[str, str, str]]:
    """(name, unit, meaning) of every field of the state dataclass ``cls``, in order."""
    return [(f.name, f.metadata["unit"], f.metadata["doc"]) for f in fields(cls)]


def delegate(*names: str):
    """Class decorator: each of ``names`` becomes a property reading and writing
    ``self.state.<name>`` (the part's callers keep reading ``part.name``; the value lives in
    the state)."""

    def prop(name: str) -> property:
        def get(self):
            return getattr(self.state, name)

        def put(self, value) -> None:
            setattr(self.state, name, value)

        return property(get, put, doc=f"``state.{name}``")

    def apply(cls):
        for name in names:
            setattr(cls, name, prop(name))
        return cls

    return apply
