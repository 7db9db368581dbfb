format_version: 1
odometry: wheels
initial_pose: [0.5, .nan, 0]
