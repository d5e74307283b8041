"""LTI tools, stability margins and integrators: arrays in, arrays out."""
