"""Vision and laser pose fusion (paper §2.2)."""
