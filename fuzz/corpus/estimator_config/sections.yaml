twist:
  scale: [0.93, 0.93]
  scale_angular_std: 0.01
  latency: 0.22
  latency_std: 0.026
  variance_long: 1.9e-3
  variance_lat: 9.7e-5
  variance_heading_per_rad: 7.6e-3
  variance_heading_per_m: 1.7e-3
landmark_sensor:
  mount: [0.2, 0, 0]
  range_std: 0.04
  range_std_per_m: 0.04
  bearing_std: 0.01
  delay: 0.04
  huber_k: .inf
  gate_probability: 0.9999
stereo:
  mount: [0.3, 0, 0]
  baseline: 0.12
  delay: 0.1
  landmarks: augmented
  map_std: 0.001
  max_landmarks: 40
