"""The scenario matrix: simulated rig tests through the default estimator, scored."""
