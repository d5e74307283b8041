"""Stewart-platform kinematics (paper §2.3)."""
