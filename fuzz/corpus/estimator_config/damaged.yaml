gyro: {scale: -1, drift: .nan}
tracker: {rate: 0, calibration: missing.yaml}
absolute: {history_steps: 1}
? [complex, key]
: 1
