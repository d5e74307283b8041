"""umbilical-design: control design toolbox for a hydraulic Stewart-platform rocket umbilical.

Importing the package is cheap: it loads no numerical library. Sub-packages import what they
need.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
