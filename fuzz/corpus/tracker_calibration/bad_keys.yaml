xs: [0, 1]
ys: [1, 0]
measured: [[0, 0]]
covariance: [[1, 0]]
readings: [0.5]
sigma: 1
