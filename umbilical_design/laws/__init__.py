"""The laws, one step or closed form each: hydraulic, impedance, platform, vision."""
