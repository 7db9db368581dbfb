odometry: [wheels
platform: {preset: thesis
