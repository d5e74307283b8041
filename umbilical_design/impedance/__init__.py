"""Impedance control: contact stability (eqs. 52-54), steady-state force error (eqs. 55-63),
and the adaptive law (eqs. 64-82)."""
