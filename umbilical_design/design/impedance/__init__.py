"""Impedance design verdicts (paper §4): contact stability, force error, following, the check job."""
