"""``python -m umbilical_design.app.cli``."""

from . import main

main()
