"""Symbolic derivation of the three-state design with sympy (paper eqs. 29-43, corrected).

Everything here is derived, not typed in: the characteristic polynomial of A - B K_f, the
gains that match the ideal third-order polynomial of eq. 42, and the full Routh-Hurwitz
conditions. The tests check the numeric code in ``three_state`` against these expressions.
Importing this module imports sympy; nothing on the fast paths imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import sympy as sp


@dataclass(frozen=True)
class Derivation:
    """The derivation's symbols and results (sympy objects)."""

    s: Any
    omega_h: Any
    zeta_h: Any
    k_sh: Any
    omega_nc: Any
    k_df: Any
    k_vf: Any
    k_af: Any
    a_matrix: Any
    b_matrix: Any
    closed_loop: Any
    characteristic: Any
    coefficients: tuple[Any, Any, Any]
    ideal: Any
    gains: dict[str, Any]
    routh: tuple[Any, Any, Any]

    def gain_functions(self) -> Any:
        """``f(omega_h, zeta_h, k_sh, omega_nc) -> (k_df, k_vf, k_af)`` as a numeric function."""
        return sp.lambdify((self.omega_h, self.zeta_h, self.k_sh, self.omega_nc),
                           (self.gains["k_df"], self.gains["k_vf"], self.gains["k_af"]), "math")

    def routh_functions(self) -> Any:
        """``f(omega_h, zeta_h, k_sh, k_df, k_vf, k_af) -> (a2, a0, a2 a1 - a0)``."""
        return sp.lambdify((self.omega_h, self.zeta_h, self.k_sh, self.k_df, self.k_vf, self.k_af),
                           self.routh, "math")


def derive() -> Derivation:
    """Derive characteristic polynomial, matched gains and Routh conditions."""
    s = sp.Symbol("s")
    w, z, k = sp.symbols("omega_h zeta_h k_sh", positive=True)
    wnc = sp.Symbol("omega_nc", positive=True)
    kdf, kvf, kaf = sp.symbols("k_df k_vf k_af", real=True)
    a = sp.Matrix([[0, 1, 0], [0, 0, 1], [0, -w**2, -2 * z * w]])        # eq. 31
    b = sp.Matrix([0, 0, w**2 * k])                                        # eq. 32
    kf = sp.Matrix([[kdf, kvf, kaf]])                                      # eq. 35
    acl = a - b * kf                                                       # eq. 38
    char = sp.expand((s * sp.eye(3) - acl).det())                          # eq. 39
    poly = sp.Poly(char, s)
    a2, a1, a0 = (poly.coeff_monomial(s**2), poly.coeff_monomial(s), poly.coeff_monomial(1))
    ideal = s**3 + 2 * wnc * s**2 + 2 * wnc**2 * s + wnc**3               # eq. 42
    ideal_poly = sp.Poly(ideal, s)
    equations = [sp.Eq(a2, ideal_poly.coeff_monomial(s**2)),             # eq. 43 (corrected)
                 sp.Eq(a1, ideal_poly.coeff_monomial(s)),
                 sp.Eq(a0, ideal_poly.coeff_monomial(1))]
    sol = sp.solve(equations, [kdf, kvf, kaf], dict=True)[0]
    gains = {"k_df": sp.simplify(sol[kdf]), "k_vf": sp.simplify(sol[kvf]),
             "k_af": sp.simplify(sol[kaf])}
    routh = (sp.expand(a2), sp.expand(a0), sp.expand(a2 * a1 - a0))       # eq. 40, completed
    return Derivation(s=s, omega_h=w, zeta_h=z, k_sh=k, omega_nc=wnc, k_df=kdf, k_vf=kvf,
                      k_af=kaf, a_matrix=a, b_matrix=b, closed_loop=acl, characteristic=char,
                      coefficients=(a2, a1, a0), ideal=ideal, gains=gains, routh=routh)


def render(derivation: Derivation | None = None, *, latex: bool = False) -> str:
    """The derivation as readable text (``sympy.pretty``-free, one step a line) or LaTeX."""
    d = derivation or derive()
    fmt = sp.latex if latex else sp.sstr
    s = d.s
    a2, a1, a0 = d.coefficients
    lines = []
    if latex:
        lines += [r"% umbilical-design: three-state feedback derivation (paper eqs. 29-43, corrected)",
                  r"\begin{align*}",
                  rf"A &= {fmt(d.a_matrix)}, \quad B = {fmt(d.b_matrix)} && \text{{(eqs. 31, 32)}}\\",
                  rf"A - BK_f &= {fmt(d.closed_loop)} && \text{{(eq. 38)}}\\",
                  rf"|sI - (A - BK_f)| &= s^3 + \left({fmt(a2)}\right)s^2 + \left({fmt(a1)}\right)s + {fmt(a0)} && \text{{(eq. 39)}}\\",
                  rf"\text{{ideal}} &= {fmt(d.ideal)} && \text{{(eq. 42)}}\\",
                  rf"k_{{df}} &= {fmt(d.gains['k_df'])}\\",
                  rf"k_{{vf}} &= {fmt(d.gains['k_vf'])}\\",
                  rf"k_{{af}} &= {fmt(d.gains['k_af'])} && \text{{(eq. 43, corrected: the }}s^2\text{{ line holds }}k_{{af}})\\",
                  rf"\text{{Routh}} &: {fmt(d.routh[0])} > 0,\; {fmt(d.routh[1])} > 0,\; {fmt(d.routh[2])} > 0 && \text{{(eq. 40, completed)}}",
                  r"\end{align*}"]
    else:
        char = sp.collect(d.characteristic, s)
        lines += ["Three-state feedback derivation (paper eqs. 29-43; eq. 43 corrected, eq. 40 completed)",
                  f"  A          = {fmt(d.a_matrix)}            (eq. 31)",
                  f"  B          = {fmt(d.b_matrix.T)}^T            (eq. 32)",
                  f"  A - B K_f  = {fmt(d.closed_loop)}            (eq. 38)",
                  f"  |sI - (A - B K_f)| = {fmt(char)}            (eq. 39)",
                  f"  ideal      = {fmt(d.ideal)}            (eq. 42, third-order Butterworth)",
                  "  coefficient matching (eq. 43; the paper's first line prints k_df where k_af belongs):",
                  f"    s^2: {fmt(a2)} = 2*omega_nc",
                  f"    s^1: {fmt(a1)} = 2*omega_nc**2",
                  f"    s^0: {fmt(a0)} = omega_nc**3",
                  f"  k_df = {fmt(d.gains['k_df'])}",
                  f"  k_vf = {fmt(d.gains['k_vf'])}",
                  f"  k_af = {fmt(d.gains['k_af'])}",
                  "  Routh-Hurwitz for s^3 + a2 s^2 + a1 s + a0 (eq. 40 states only the last):",
                  f"    a2 = {fmt(d.routh[0])} > 0",
                  f"    a0 = {fmt(d.routh[1])} > 0",
                  f"    a2*a1 - a0 = {fmt(d.routh[2])} > 0"]
    return "\n".join(lines)
