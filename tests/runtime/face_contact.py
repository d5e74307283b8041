"""The gain file's rig as the idealised plants of ``sim.docking`` model it: a port face and no
guide pins (``CoupledDockingPlant``'s contact is a spring at the port's face; with its lateral
pin spring off nothing bears sideways). The runtime reads the pins' geometry from the gain file
(issue 14: the gate armed at the pins' reach, the approach's last part at the insertion speed, the
lateral admittance carried by the pins once they are in the bores); these tests' ports stand 20-100
mm ahead, where a 97 mm pin would already be deep in its bore. So the geometry given here is the
plant's: a 20 mm pin with a 1 mm chamfer (the contact window then opens 40 mm before the face),
and the insertion at the approach's speed (no pins to meet slowly)."""

from __future__ import annotations

import dataclasses


def face_contact_gains(gains):
    """``gains`` with the plant's docking geometry and insertion speed of a pinless face contact."""
    p = gains.plant
    docking = dataclasses.replace(p.docking, pin_length_m=0.02, chamfer_width_m=0.001)
    comp = dataclasses.replace(p.compliance, insertion_speed_m_s=gains.limits.approach_speed_max_m_s)
    return dataclasses.replace(gains, plant=dataclasses.replace(p, docking=docking, compliance=comp))
