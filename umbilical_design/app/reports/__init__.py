"""Plots and reports. The only package that imports matplotlib (Agg, no pyplot state)."""
