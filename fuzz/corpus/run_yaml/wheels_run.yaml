format_version: 1
odometry: wheels
platform:
  name: thesis
  modules:
    - name: WM1
      position: [0.25, -0.20000000000000001]
      wheel_radius: 0.050000000000000003
      drive_encoder_periods: 500
      drive_gear_ratio: 30
      steer_encoder_periods: 500
      steer_gear_ratio: 127.5
      steering_offset: 0
      steerable: true
    - name: WM2
      position: [0.25, 0.20000000000000001]
      wheel_radius: 0.050000000000000003
      drive_encoder_periods: 500
      drive_gear_ratio: 30
      steer_encoder_periods: 500
      steer_gear_ratio: 127.5
      steering_offset: 0
      steerable: true
    - name: WM3
      position: [-0.25, 0.20000000000000001]
      wheel_radius: 0.050000000000000003
      drive_encoder_periods: 500
      drive_gear_ratio: 30
      steer_encoder_periods: 500
      steer_gear_ratio: 127.5
      steering_offset: 0
      steerable: true
    - name: WM4
      position: [-0.25, -0.20000000000000001]
      wheel_radius: 0.050000000000000003
      drive_encoder_periods: 500
      drive_gear_ratio: 30
      steer_encoder_periods: 500
      steer_gear_ratio: 127.5
      steering_offset: 0
      steerable: true
initial_pose: [2.5, 1.5, 0]
sensors: [odometry, gyro, tracker]
