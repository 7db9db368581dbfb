#!/usr/bin/env python3
"""Soak test (issue 17, docs/reliability.md): a long simulated run with odometry, gyro and
tracker, estimated by the CLI, scored window by window.

    python3 scripts/soak.py --hours 24 --out /tmp/soak       # the full soak (a few minutes)
    python3 scripts/soak.py --minutes 10 --out /tmp/soak     # the CI version

Passes when, in every window (12 of them), the filter's mean NEES lies in the 95 % interval
of one 3-dof chi-square draw, [0.216, 9.35] (loose, since a window's rows are correlated, but
from theory), and the largest position error of the last window is at most twice the first's:
the error stays bounded. Prints one JSON line; exit status 1 when a check fails."""

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

CHI2_3_LOW, CHI2_3_HIGH = 0.2158, 9.348  # 2.5 % and 97.5 % quantiles of chi-square, 3 dof
RADIUS_M, SPEED_MPS = 1.75, 0.3


def run(cmd):
    start = time.time()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.time() - start


def measured(cmd, out_dir):
    """Runs `cmd` under /usr/bin/time: its wall time, CPU seconds and peak memory [MB]."""
    report = os.path.join(out_dir, "time.txt")
    start = time.time()
    subprocess.run(["/usr/bin/time", "-o", report, "-f", "%M %U %S"] + cmd, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.time() - start
    peak_kb, user, system = open(report).read().split()[-3:]
    return wall, float(user) + float(system), float(peak_kb) / 1024.0


def read_csv(path, columns):
    """The numeric columns of an omniloc CSV, read in blocks (files of millions of rows)."""
    blocks = []
    with open(path) as f:
        f.readline()
        while True:
            lines = f.readlines(64 << 20)
            if not lines:
                break
            blocks.append(np.loadtxt(lines, delimiter=",", usecols=columns, ndmin=2))
    return np.vstack(blocks)


def scores(truth, estimate):
    """Position error and NEES of each estimate row at a truth time (both at odometry times)."""
    index = np.searchsorted(truth[:, 0], estimate[:, 0])
    keep = (index < len(truth)) & (truth[np.minimum(index, len(truth) - 1), 0] == estimate[:, 0])
    t, e = truth[index[keep]], estimate[keep]
    err = np.column_stack([t[:, 1] - e[:, 1], t[:, 2] - e[:, 2],
                           np.angle(np.exp(1j * (t[:, 3] - e[:, 3])))])
    cov = np.empty((len(e), 3, 3))
    for (i, j), c in {(0, 0): 4, (0, 1): 5, (0, 2): 6, (1, 1): 7, (1, 2): 8, (2, 2): 9}.items():
        cov[:, i, j] = cov[:, j, i] = e[:, c]
    # As omniloc's nees(): a covariance whose smallest eigenvalue is at most 1e-12 of its trace
    # is singular (the exact initial pose), and its row has no NEES (NaN here).
    eig = np.linalg.eigvalsh(cov)
    regular = eig[:, 0] > 1e-12 * np.maximum(eig.sum(axis=1), 1e-300)
    nees = np.full(len(e), np.nan)
    nees[regular] = np.einsum("ni,ni->n", err[regular],
                              np.linalg.solve(cov[regular], err[regular][:, :, None])[:, :, 0])
    return e[:, 0], np.hypot(err[:, 0], err[:, 1]), nees


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    length = parser.add_mutually_exclusive_group()
    length.add_argument("--hours", type=float)
    length.add_argument("--minutes", type=float)
    parser.add_argument("--out", required=True, help="folder for the run (it is replaced)")
    parser.add_argument("--cli", default=os.path.join(os.path.dirname(__file__), "..", "build",
                                                      "release", "omniloc"))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--windows", type=int, default=12)
    a = parser.parse_args()
    seconds = 3600.0 * a.hours if a.hours else 60.0 * (a.minutes or 10.0)
    turns = seconds * SPEED_MPS / (2.0 * math.pi * RADIUS_M)

    simulate_s = run([a.cli, "simulate", "--scenario", "circle", "--radius", str(RADIUS_M),
                      "--speed", str(SPEED_MPS), "--turns", f"{turns:.6f}",
                      "--sensors", "odometry,gyro,tracker", "--seed", str(a.seed),
                      "--out", a.out, "--force"])
    estimate_path = os.path.join(a.out, "estimate.csv")
    estimate_s, estimate_cpu_s, estimate_peak_mb = measured(
        [a.cli, "estimate", a.out, "--out", estimate_path], a.out)

    truth = read_csv(os.path.join(a.out, "groundtruth.csv"), (0, 1, 2, 3))
    t, position_error, nees = scores(truth, read_csv(estimate_path, tuple(range(10))))
    finite = np.isfinite(nees)
    windows = []
    for part in np.array_split(np.arange(len(t)), a.windows):
        ok = part[finite[part]]
        windows.append({"t_end": float(t[part[-1]]),
                        "rmse_position": float(np.sqrt(np.mean(position_error[part] ** 2))),
                        "max_position_error": float(np.max(position_error[part])),
                        "nees_mean": float(np.mean(nees[ok])) if len(ok) else None})
    nees_ok = all(w["nees_mean"] is not None and CHI2_3_LOW <= w["nees_mean"] <= CHI2_3_HIGH
                  for w in windows)
    bounded = windows[-1]["max_position_error"] <= 2.0 * windows[0]["max_position_error"]
    result = {"duration_s": float(t[-1] - t[0]), "rows": int(len(t)),
              "simulate_s": round(simulate_s, 1), "estimate_s": round(estimate_s, 1),
              "estimate_cpu_s": round(estimate_cpu_s, 1),
              "estimate_peak_rss_mb": round(estimate_peak_mb, 1),
              "nees_mean": float(np.mean(nees[finite])),
              "max_position_error": float(np.max(position_error)),
              "nees_band": [CHI2_3_LOW, CHI2_3_HIGH], "nees_in_band": nees_ok,
              "error_bounded": bounded, "windows": windows}
    print(json.dumps(result))
    return 0 if nees_ok and bounded else 1


if __name__ == "__main__":
    sys.exit(main())
