#!/usr/bin/python3
"""Figures of docs/accuracy.md: a recorded run's estimate against its motion-capture truth.

Usage: plot_accuracy.py RUN_DIR TITLE OUT.png
RUN_DIR holds groundtruth.csv, landmarks.csv and estimate.csv (omniloc estimate's CSV). Needs
Debian's python3-matplotlib (and numpy).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    data = np.array([[float(v) for v in r] for r in body if r])
    return {name: data[:, i] for i, name in enumerate(header)}


def main():
    run, title, out = sys.argv[1], sys.argv[2], sys.argv[3]
    truth = table(f"{run}/groundtruth.csv")
    est = table(f"{run}/estimate.csv")
    marks = table(f"{run}/landmarks.csv")
    # Truth at the estimate's times, only within the truth's samples (no interpolation across
    # a gap of more than ten median intervals, as omniloc evaluate).
    t = truth["t"]
    gap = 10.0 * np.median(np.diff(t))
    idx = np.searchsorted(t, est["t"])
    ok = (idx > 0) & (idx < len(t))
    idx = np.clip(idx, 1, len(t) - 1)
    ok &= (t[idx] - t[idx - 1]) <= gap
    f = (est["t"] - t[idx - 1]) / (t[idx] - t[idx - 1])
    tx = truth["x"][idx - 1] + f * (truth["x"][idx] - truth["x"][idx - 1])
    ty = truth["y"][idx - 1] + f * (truth["y"][idx] - truth["y"][idx - 1])
    error = np.hypot(tx - est["x"], ty - est["y"])
    sigma = np.sqrt(est["cov_xx"] + est["cov_yy"])

    fig, (ax_xy, ax_e) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.2, 1]})
    ax_xy.plot(truth["x"], truth["y"], color="0.55", lw=1.0, label="truth (motion capture)")
    ax_xy.plot(est["x"], est["y"], color="tab:blue", lw=0.8, label="omniloc (causal)")
    ax_xy.scatter(marks["x"], marks["y"], marker="^", color="tab:red", s=28, label="landmarks", zorder=3)
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.legend(loc="best", fontsize=8)
    ax_xy.grid(alpha=0.3)
    ax_xy.set_title(f"{title}: trajectory")

    te = est["t"] - est["t"][0]
    ax_e.plot(te[ok], error[ok], color="tab:blue", lw=0.8, label="position error")
    ax_e.plot(te, 2.0 * sigma, color="tab:orange", lw=0.8, label=r"$2\sqrt{\sigma_x^2+\sigma_y^2}$ (filter)")
    rmse = np.sqrt(np.mean(error[ok] ** 2))
    ax_e.axhline(rmse, color="0.3", ls="--", lw=0.8, label=f"RMSE {rmse:.3f} m")
    ax_e.set_xlabel("time since the pose was found [s]")
    ax_e.set_ylabel("[m]")
    ax_e.set_ylim(0.0, max(4.0 * rmse, np.percentile(error[ok], 99)))
    ax_e.legend(loc="upper right", fontsize=8)
    ax_e.grid(alpha=0.3)
    ax_e.set_title(f"{title}: error against time")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
