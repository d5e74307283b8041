"""Stewart-platform kinematics (paper §2.3, eqs. 11-13)."""

from .stewart import ForwardResult, ForwardTracker, Stewart, rotation

__all__ = ["ForwardResult", "ForwardTracker", "Stewart", "rotation"]
