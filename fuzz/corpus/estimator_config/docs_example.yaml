platform:
  preset: rectangle
  half_length: 0.30
  half_width: 0.25
  wheel_radius: 0.05
kinematics: lsq
odometry:
  variance_basis: 1.4e-4
initial_pose: [0.5, 2.5, 0.0]
initial_covariance: [1.0e-4, 1.0e-4, 3.0e-4]
