producer: omniloc import litw
import:
  dataset: litw
  source: /tmp/fz-sim/litw-small
  time_origin_s: 0
  twist_rows: 39
  twist_same_time_dropped: 0
  landmarks: 17
  observations: 39
  dropped_robot_sightings: 0
  dropped_unknown_barcodes: 0
  dropped_unmapped_landmarks: 0
  groundtruth_rows: 39
  dropped_invalid_truth: 0
  dropped_same_time_truth: 0
format_version: 1
odometry: twist
sensors: [twist, landmarks]
twist:
  scale: [1, 0.953]
  scale_angular_std: 0
  latency: 0
  latency_std: 0
  variance_long: 0.019965522198034786
  variance_lat: 0.019965522198034786
  variance_heading_per_rad: 0
  variance_heading_per_m: 0.0369751301578531
landmark_sensor:
  mount: [0.2190162668, 0, 0]
  range_std: 0.030005999999999998
  range_std_per_m: 0
  bearing_std: 0.025911999999999998
  delay: 0.065
  huber_k: 2
  gate_probability: 0.9999
