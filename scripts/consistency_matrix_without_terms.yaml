# The estimator without the terms that a truth richer than its model needs (docs/fusion.md,
# "A truth the filter does not share"): scripts/consistency_matrix.py's "without terms"
# columns. Merge it after any other --config.
gyro:
  drift_random_walk: 0        # the drift error does not grow after the standstill
tracker:
  delay_std: 0                # the configured delay is exact
  noise_correlation_time: 0   # the fixes' noise is white
odometry:
  wheel_correlation: 0        # the thesis's diagonal C_ds
