"""Designing for what the rig can deliver and for its declared uncertainty.

- :mod:`.omega`: omega_nc backed off from the requested value to the widest the rig delivers
  (place-poles' limits and the coupled proof, the criteria the design steps judge);
- :mod:`.relief`: when no omega_nc does, the binding criterion and the plant parameters that
  would relieve it, from finite-difference sensitivities checked by a re-run;
- :mod:`.rig`: the back-off every design makes (nominal and robust), or its refusal with the
  relief and the slowest leg-observer pole that designs;
- :mod:`.latched`: the engaged admittance on the rig's own mount (design step 2) and its relief;
- :mod:`.design_set`: the design set of scenarios drawn from a dispersion file;
- :mod:`.observer`: the leg observer's pole with omega_nc, for the design set's worst coupled
  margin (damping and decay rate);
- :mod:`.choices`: the robust choices (omega_nc, the proven contact-stiffness range, the
  following case) and the design set's worst-case margins of the chosen design;
- :mod:`.adaptive`: the adaptive law's gamma1, gamma2 for the design set (design step 3).
"""
