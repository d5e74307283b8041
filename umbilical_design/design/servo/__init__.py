"""The per-leg servo design (paper §3): three-state gains, PID, pole placement, the flow study."""
