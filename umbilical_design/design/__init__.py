"""Design jobs and analyses: servo, impedance, the coupled platform, the single axis."""
