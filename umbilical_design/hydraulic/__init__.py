"""Hydraulic servo: valve flow law and compensation, linear servo model, three-state design."""
