"""The single-axis contact loop and the adaptive design run."""
