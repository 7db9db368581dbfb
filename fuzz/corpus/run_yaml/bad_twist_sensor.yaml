odometry: twist
sensors: [odometry]
twist: {scale: [1, -1]}
landing_sensor: {}
