platform:
  name: three-wheeler
  modules:
    - name: front
      position: [0.30, 0.0]
      wheel_radius: 0.05
      drive_encoder_periods: 500
      drive_gear_ratio: 30
      steer_encoder_periods: 500
      steer_gear_ratio: 127.5
      steering_offset: 0.0
      steerable: true
    - {name: rear-left, position: [-0.20, 0.20], steerable: false}
    - {name: rear-right, position: [-0.20, -0.20], steerable: false}
kinematics: averaging
