"""The plant file: its sections (``sections``), each declared once, and ``Plant``."""
