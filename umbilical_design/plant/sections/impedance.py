"""THE axis-impedance type: the target impedance of one Cartesian axis (eq. 45), declared once.

The plant file's ``[impedance]`` (:class:`~umbilical_design.plant.file.ImpedanceTargets`), the gain
file's ``[impedance]`` (:class:`~umbilical_design.gainfile.file.ImpedanceSection`) and impedance-check
(:class:`~umbilical_design.design.impedance.check.AxisSpec`) all hold :class:`AxisImpedance`: the files
store it column-wise (one six-list per field, x y z roll pitch yaw, the file layout), declared
with :func:`axis_column` from the field's own unit, meaning and bounds, and give it back per
axis through :class:`ImpedanceColumns`.

Adding a per-axis quantity (a design criterion, say): declare the field here with
:func:`axis_param` (its file column name, unit, meaning, bounds), and an
``<column>: tuple[float, ...] = axis_column("<field>")`` line in each file section that stores
it; ``axes``, ``axis(n)`` and :func:`columns_of` carry it from then on. A section that does not
store a field gives the field's default (so give the field a default if some section leaves it
out), and ``columns_of(axes, for_section=...)`` leaves it out of that section's columns.

The parameter layer (tests/test_layers.py): nothing here imports a law.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Iterable

from ...core.schema import check_bounds, param

AXES = ("x", "y", "z", "roll", "pitch", "yaw")
"""Cartesian impedance axes: translations [m, N] then rotations [rad, N m]; x is the insertion axis."""

AXES_DOC = " (x, y, z [SI translational]; roll, pitch, yaw [SI rotational])"
"""What a six-list field's doc says about its order and units."""


def axes_param(unit: str, doc: str, **bounds: Any) -> Any:
    """Declare a six-list field, one number per axis in the order of :data:`AXES` (for per-axis
    quantities that are not :class:`AxisImpedance` fields: the environment, f_r, evidence).

    Parameters
    ----------
    unit
        ``"<translational> | <rotational>"`` SI units.
    doc
        One-line meaning (the axes' order and units are appended).
    **bounds
        ``gt``, ``ge``, ``lt``, ``le``, checked on each of the six (and ``default``, ``why``
        as for ``param``).

    Returns
    -------
    dataclasses.Field
        A ``param(kind=list, length=6)`` field.

    Examples
    --------
    >>> f = axes_param("N | N m", "desired contact force f_r")
    >>> f.metadata["length"], f.metadata["doc"].endswith(AXES_DOC)
    (6, True)
    """
    return param(unit=unit, doc=doc + AXES_DOC, kind=list, length=len(AXES), **bounds)


def axis_param(*, column: str, unit: str, doc: str, **bounds: float) -> Any:
    """Declare a field of a per-axis type: :func:`~umbilical_design.core.schema.param` plus the name
    of the six-list column the files store it in.

    Parameters
    ----------
    column
        Key of the six-list in a file section (``"mass"`` for ``m_d``).
    unit
        ``"<translational> | <rotational>"`` SI units (``"kg | kg m^2"``).
    doc
        One-line meaning.
    **bounds
        ``gt``, ``ge``, ``lt``, ``le`` as for ``param``.

    Returns
    -------
    dataclasses.Field
        The field, its metadata carrying ``column`` beside the usual declaration.

    Examples
    --------
    >>> import dataclasses
    >>> f = {f.name: f for f in dataclasses.fields(AxisImpedance)}["k_d"]
    >>> (f.metadata["column"], f.metadata["gt"])
    ('stiffness', 0)
    """
    f = param(unit=unit, doc=doc, **bounds)
    return dataclasses.field(metadata={**f.metadata, "column": column})


@dataclass(frozen=True, kw_only=True)
class AxisImpedance:
    """Target impedance of one Cartesian axis (paper eq. 45: m_d e'' + b_d e' + k_d e = f - f_r).

    Translations in N, m; rotations in N m, rad.

    Attributes
    ----------
    m_d
        Target inertia [kg | kg m^2] (file column ``mass``).
    b_d
        Target damping [N s/m | N m s/rad] (file column ``damping``; impedance-check --suggest
        chooses it).
    k_d
        Target stiffness [N/m | N m/rad] (file column ``stiffness``).

    Examples
    --------
    >>> import math
    >>> a = AxisImpedance(m_d=20.0, b_d=4640.0, k_d=2000.0)
    >>> round(a.b_d / (2 * math.sqrt(a.m_d * a.k_d)), 3)   # zeta_d = b_d / (2 sqrt(m_d k_d))
    11.6
    """

    m_d: float = axis_param(column="mass", unit="kg | kg m^2", doc="target inertia m_d", gt=0)
    b_d: float = axis_param(column="damping", unit="N s/m | N m s/rad",
                            doc="target damping b_d (impedance-check --suggest chooses it)", ge=0)
    k_d: float = axis_param(column="stiffness", unit="N/m | N m/rad", doc="target stiffness k_d", gt=0)

    def __post_init__(self) -> None:
        check_bounds(self, "impedance.")


def _columns() -> dict[str, dataclasses.Field]:
    return {f.metadata["column"]: f for f in dataclasses.fields(AxisImpedance)}


def axis_column(name: str, **default: Any) -> Any:
    """The six-list file field storing :class:`AxisImpedance` field ``name`` per axis: unit,
    meaning and bounds are that field's (declared once, on the axis type).

    Parameters
    ----------
    name
        An :class:`AxisImpedance` field (``"m_d"``, ``"b_d"``, ``"k_d"``).
    **default
        ``default`` and ``why`` of this file's column, as for ``param`` (a section's own).

    Returns
    -------
    dataclasses.Field
        A ``param(kind=list, length=6)`` field; declare it under the field's column name.

    Examples
    --------
    >>> f = axis_column("b_d")
    >>> (f.metadata["length"], f.metadata["ge"], f.metadata["unit"])
    (6, 0, 'N s/m | N m s/rad')
    """
    meta = {f.name: f for f in dataclasses.fields(AxisImpedance)}[name].metadata
    bounds = {k: meta[k] for k in ("gt", "ge", "lt", "le") if meta[k] is not None}
    return axes_param(meta["unit"], meta["doc"], **bounds, **default)


class ImpedanceColumns:
    """Mixin of a file section that stores :class:`AxisImpedance` column-wise (the plant file's
    and the gain file's ``[impedance]``): the section's columns read back per axis."""

    def axis(self, n: int) -> AxisImpedance:
        """The target impedance of axis ``n`` (0..5, the order of :data:`AXES`).

        Parameters
        ----------
        n
            Axis index: 0 x, 1 y, 2 z, 3 roll, 4 pitch, 5 yaw.

        Returns
        -------
        AxisImpedance
            That axis's m_d, b_d, k_d (and every other per-axis field the type declares).

        Examples
        --------
        >>> from umbilical_design.plant.file import default_plant
        >>> imp = default_plant().impedance
        >>> imp.axis(3).k_d == imp.stiffness[3]
        True
        """
        return AxisImpedance(**{f.name: getattr(self, col)[n] for col, f in _columns().items() if hasattr(self, col)})

    @property
    def axes(self) -> tuple[AxisImpedance, ...]:
        """The six axes' target impedances, in the order of :data:`AXES`."""
        return tuple(self.axis(n) for n in range(len(AXES)))


def columns_of(axes: Iterable[AxisImpedance], *, for_section: type | None = None) -> dict[str, tuple[float, ...]]:
    """The file columns of six :class:`AxisImpedance` (the inverse of ``ImpedanceColumns.axes``).

    Parameters
    ----------
    axes
        Six target impedances in the order of :data:`AXES`.
    for_section
        A section dataclass: only the columns it declares (default: every column).

    Returns
    -------
    dict
        Column name (``"mass"``, ``"damping"``, ``"stiffness"``) -> six floats, ready to pass
        to a section's constructor.

    Examples
    --------
    >>> a = AxisImpedance(m_d=1.0, b_d=2.0, k_d=3.0)
    >>> columns_of([a] * 6)["damping"]
    (2.0, 2.0, 2.0, 2.0, 2.0, 2.0)
    """
    axes = tuple(axes)
    if len(axes) != len(AXES):
        raise ValueError(f"columns_of needs {len(AXES)} axes, got {len(axes)}")
    keep = None if for_section is None else {f.name for f in dataclasses.fields(for_section)}
    return {col: tuple(float(getattr(a, f.name)) for a in axes) for col, f in _columns().items()
            if keep is None or col in keep}


__all__ = ["AXES", "AXES_DOC", "AxisImpedance", "ImpedanceColumns", "axes_param", "axis_column", "axis_param",
           "columns_of"]
