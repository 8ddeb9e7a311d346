"""Where the model fails and which effect is missing: the statistics (statistics, ensemble, coverage: pure,
arrays in and verdicts out), the orchestration through a simulator callable (diagnose), the hidden-effect
datasets (synth) and the calibration of the intervals (calibrate_intervals)."""
