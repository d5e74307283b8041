"""Exports of a gain file to the formats other controllers read.

- :mod:`.ros2_rules`: the parameter rules of ros2_controllers' admittance_controller and a
  validator applying them to a parameter file.
- :mod:`.ros2_discrete`: that controller's discrete integration of the target impedance, per
  axis, in free space and against the stiffest port: stability and the contact verdict.
- :mod:`.ros2_admittance`: the parameter file itself, from a gain file's ``[impedance]``.
- :mod:`.runtime_json`: the runtime's whole configuration as JSON (a verified file only), and
  :mod:`.runtime_schema`: its JSON Schema, shipped in ``data/schema/``.
"""
