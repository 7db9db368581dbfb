gyro:
  scale: 0.9835
  drift: -7.8e-4
  drift_std: 1e-4
  time_variance: 9.475e-7
  rate_variance: 5e-4
  drift_from_standstill: false
  min_standstill: 5
  max_wait: 0.05
tracker:
  delay: 0.18
  delay_compensation: true
  rate: 33
  systematic_std: 0.03
  uncalibrated_std: 0.05
  lever_arm: [0.1, 0]
  max_lead: 0.5
  residual_correlated: true
  residual_length: 0.5
  residual_shape: uniform
absolute:
  max_acceleration: [1, 1, 2]
  gate_probability: 0.9999
  history_steps: 200
odometry: {wheel_correlation: 0.1, max_misalignment: 3e-4, fighting_slip: 1}
