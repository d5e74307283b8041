"""The gain file's rig as the idealised plants of ``sim.reference_plant`` model it: a port face and no
guide pins (``ReferencePlant``'s contact is a spring at the port's face; its lateral pin
spring, where a test fits one, is the only thing that bears sideways). The runtime reads the pins
from the gain file (the gate armed at the pins' reach, the approach's last part at the
insertion speed, docking once the pins reach the port, the engaged admittance): these tests'
ports stand 20-100 mm ahead, where a 97 mm pin would already be deep in its bore. So the plant
here says so: ``[compliance] enabled = false`` -- the docking impedance on the tracked port
throughout, the approach to the face at its speed."""

from __future__ import annotations

import dataclasses


def face_contact_gains(gains):
    """``gains`` with the plant's ``[compliance]`` off: a port face with no guide pins -- and no
    ``[docking]`` proof (it was bound to the shipped plant; this variant never docked)."""
    return unproven(gains, plant=dataclasses.replace(gains.plant,
                                                      compliance=dataclasses.replace(gains.plant.compliance,
                                                                                     enabled=False)))


def unproven(gains, **changes):
    """``gains`` with ``changes`` (``dataclasses.replace`` fields) and without its ``[docking]``
    section: a variant of a proven file is not proven (its binding would name the change)."""
    sections = {k: v for k, v in (changes.pop("sections", None) or gains.sections).items() if k != "docking"}
    provenance = {k: v for k, v in gains.section_provenance.items() if k != "docking"}
    return dataclasses.replace(gains, sections=sections, section_provenance=provenance, **changes)
