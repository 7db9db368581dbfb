format_version: 1
odometry: wheels
platform: {preset: rectangle, half_length: 0.3}
initial_pose: [0.5, 2.5, 0]
sensors: [odometry, gyro]
stereo:
  mount: [0.3, 0, 0]
  baseline: 0.12
  pixel_variance: [1, 1]
