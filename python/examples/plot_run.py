#!/usr/bin/python3
"""Simulate (or read) a run, estimate it, and plot the truth against the estimate.

A notebook-style walk through the Python bindings (docs/python.md); each block below is a
cell. Runs headless (MPLBACKEND=Agg is the default here) and writes a PNG:

    PYTHONPATH=build/release/python /usr/bin/python3 python/examples/plot_run.py --out run.png
    python3 python/examples/plot_run.py --run some/run_dir --out run.png   # after set-up

Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib).
"""

import argparse
import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402

try:
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError:
    raise SystemExit("plot_run.py needs matplotlib: apt-get install python3-matplotlib, and run "
                     "it with Debian's /usr/bin/python3")

import omniloc  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--run", help="a run directory to read (default: simulate one)")
parser.add_argument("--out", default="plot_run.png", help="the PNG to write")
parser.add_argument("--seed", type=int, default=3, help="the simulation's seed")
args = parser.parse_args()

# %% The run: a circle of 1.75 m with wheel odometry, a gyro and the magnetic tracker, simulated
# in memory (simulate(..., out=DIR) would also write the run directory), or read from disk.
if args.run:
    run = omniloc.read_run(args.run)
    title = args.run
else:
    run = omniloc.simulate("circle", radius=1.75, sensors="odometry,gyro,tracker",
                           seed=args.seed)
    title = f"simulated circle, seed {args.seed}"
print("sensors:", run["sensors"], "| odometry samples:", len(run["odometry"]))

# %% Estimate it twice: every sensor of the run, and the wheels alone (dead reckoning).
fused = omniloc.estimate(run)
wheels = omniloc.estimate(run, sensors=["odometry"])
print("counters (tracker):", {k: v for k, v in fused["counters"]["tracker"].items() if v})

# %% Score both against the truth, as `omniloc evaluate --json` does.
for name, result in [("all sensors", fused), ("odometry only", wheels)]:
    m = omniloc.evaluate(run, result)
    print(f"{name:14s} end error {np.hypot(m['e_long'], m['e_lat']):.4f} m, "
          f"RMSE {m['rmse_position']:.4f} m, mean NEES {m['nees_mean']:.2f}")

# %% Plot: the paths, and the fused estimate's position error with its 3-sigma band.
truth = run["groundtruth"]
figure, (path_axes, error_axes) = plt.subplots(1, 2, figsize=(12, 5))
path_axes.plot(truth[:, 1], truth[:, 2], "k-", lw=2, label="truth")
path_axes.plot(wheels["pose"][:, 0], wheels["pose"][:, 1], "C1--", label="odometry only")
path_axes.plot(fused["pose"][:, 0], fused["pose"][:, 1], "C0-", label="all sensors")
if run["tracker"] is not None:
    path_axes.plot(run["tracker"][::10, 1], run["tracker"][::10, 2], "C2.", ms=2,
                   label="tracker fixes (raw)")
path_axes.set(xlabel="x [m]", ylabel="y [m]", title=title, aspect="equal")
path_axes.legend(loc="best")

true_x = np.interp(fused["t"], truth[:, 0], truth[:, 1])
true_y = np.interp(fused["t"], truth[:, 0], truth[:, 2])
error = np.hypot(fused["pose"][:, 0] - true_x, fused["pose"][:, 1] - true_y)
sigma = np.sqrt(fused["covariance"][:, 0, 0] + fused["covariance"][:, 1, 1])
error_axes.plot(fused["t"], error * 1e3, "C0-", label="|position error|")
error_axes.fill_between(fused["t"], 0, 3 * sigma * 1e3, color="C0", alpha=0.2,
                        label="3 sigma (x and y)")
error_axes.set(xlabel="t [s]", ylabel="[mm]", title="all sensors: error and its bound")
error_axes.legend(loc="best")
figure.tight_layout()
figure.savefig(args.out, dpi=110)
print("wrote", args.out)
