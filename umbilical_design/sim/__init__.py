"""Closed-loop simulations: the single-axis contact loop and (later) the 6-dof docking."""
