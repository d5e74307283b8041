"""Stewart-platform kinematics (paper §2.3, eqs. 11-13)."""

from .forward_tracker import ForwardTracker
from .stewart import ForwardResult, Stewart, rotation

__all__ = ["ForwardResult", "ForwardTracker", "Stewart", "rotation"]
