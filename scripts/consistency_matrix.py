#!/usr/bin/env python3
"""The consistency matrix (docs/fusion.md, "A truth the filter does not share").

Rows: each term of the realistic truth alone (`--noise default --set ...`), all of them together
(`--noise realistic`), and none (`--noise default`, the filter's own model). Columns: the sensors
used (odometry; + gyro; + tracker), each with the filter's default terms ("with terms": the
drift's random walk, the delay state, the table's floor and noise correlation from its survey,
the odometry's wheel correlation calibrated from runs of the same truth) and without them
(scripts/consistency_matrix_without_terms.yaml, the filter as it was before these terms).
Cells: the mean final NEES over the seeds and the mean NEES over time (`omniloc evaluate`'s
nees_final and nees_mean), the final one flagged when outside its 95 % chi-square band.

Every number comes from the CLI: `omniloc simulate`, `omniloc calibrate odometry`,
`omniloc estimate` and `omniloc evaluate --json`, in a scratch folder, on every core.

    python3 scripts/consistency_matrix.py --seeds 200 --out matrix/    # about 25 min on 2 cores
    python3 scripts/consistency_matrix.py --seeds 10 --rows all,none   # a quick look

Writes OUT/matrix.json (every cell, the commands' forms, the seeds) and OUT/matrix.md (the
table docs/fusion.md shows).
"""

import argparse
import json
import math
import multiprocessing
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WITHOUT_TERMS = os.path.join(ROOT, "scripts", "consistency_matrix_without_terms.yaml")

# name, what it is, the simulate options that make the truth
ROWS = [
    ("none", "none (the filter's own model)", ["--noise", "default"]),
    ("drift", "gyro drift wanders (100 deg/h, 1 h)",
     ["--noise", "default", "--set", "gyro.drift_instability=4.848e-4"]),
    ("slip_correlation", "wheel slips partly cancel (rho -0.25)",
     ["--noise", "default", "--set", "odometry.slip_correlation=-0.25"]),
    ("slip_common", "common-mode wheel slip (rho +0.5)",
     ["--noise", "default", "--set", "odometry.slip_correlation=0.5"]),
    ("slip_tails", "heavy-tailed slip (2 % bursts x5)",
     ["--noise", "default", "--set", "odometry.slip_outlier_probability=0.02"]),
    ("offsets", "per-lab radius and steering offsets",
     ["--noise", "default", "--set", "odometry.radius_error_std=0.001",
      "--set", "odometry.steering_offset_std=0.002"]),
    ("delay", "tracker delay +5 ms, jitter 2 ms",
     ["--noise", "default", "--set", "tracker.delay=0.185", "--set", "tracker.delay_jitter=0.002"]),
    ("delay40", "tracker delay +40 ms",
     ["--noise", "default", "--set", "tracker.delay=0.22"]),
    ("coloured", "tracker noise coloured (0.1 s)",
     ["--noise", "default", "--set", "tracker.noise_correlation_time=0.1"]),
    ("placement", "survey probe misplaced (3 cm)",
     ["--noise", "default", "--set", "tracker.survey_placement_std=0.03"]),
    ("all", "all of them (--noise realistic)", ["--noise", "realistic"]),
]

SENSOR_SETS = [("odometry", "odometry"), ("+gyro", "odometry,gyro"),
               ("+tracker", "odometry,gyro,tracker")]
FILTERS = ["with", "without"]
SCENARIO = ["--scenario", "circle", "--radius", "1.75", "--wheels", "iwc"]


def omniloc_binary(given):
    if given:
        return given
    for candidate in (os.path.join(ROOT, "build", "release", "omniloc"),
                      shutil.which("omniloc") or ""):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    sys.exit("consistency_matrix.py: no omniloc executable (build it, or give --omniloc)")


def run(command):
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise RuntimeError(" ".join(command) + "\n" + done.stderr)
    return done.stdout


def calibrate_odometry(task):
    """The odometry model of a row's truth, as a user would calibrate it: 10 straights and
    10 circles of that truth, `calibrate odometry --model correlated`."""
    omniloc, row, scratch, seeds = task
    folder = tempfile.mkdtemp(prefix="calibration-", dir=scratch)
    runs = []
    for k in range(seeds):
        seed = str(50001 + k)
        for name, motion in (("straight", ["--scenario", "straight", "--length", "4"]),
                             ("circle", ["--scenario", "circle", "--radius", "1"])):
            out = os.path.join(folder, f"{name}-{seed}")
            run([omniloc, "simulate", *motion, "--wheels", "awc", "--sensors", "odometry",
                 *row[2], "--seed", seed, "--out", out])
            runs.append(out)
    model = os.path.join(scratch, f"odometry-{row[0]}.yaml")
    run([omniloc, "calibrate", "odometry", *runs, "--model", "correlated", "--out", model])
    shutil.rmtree(folder)
    return row[0], model


def one_seed(task):
    """Every cell's terms for one seed of one row."""
    omniloc, row, seed, scratch, odometry_model = task
    folder = tempfile.mkdtemp(prefix=f"{row[0]}-{seed}-", dir=scratch)
    try:
        run([omniloc, "simulate", *SCENARIO, "--sensors", "odometry,gyro,tracker", *row[2],
             "--seed", str(seed), "--out", folder])
        cells = {}
        for sensors_name, sensors in SENSOR_SETS:
            for filter_name in FILTERS:
                config = (["--config", odometry_model] if filter_name == "with"
                          else ["--config", WITHOUT_TERMS])
                estimate = os.path.join(folder, "estimate.csv")
                run([omniloc, "estimate", folder, "--sensors", sensors, *config,
                     "--out", estimate])
                result = json.loads(run([omniloc, "evaluate", folder, estimate, "--json"]))
                cells[f"{sensors_name}/{filter_name}"] = (result["nees_final"],
                                                           result["nees_mean"],
                                                           result["rmse_position"])
        return row[0], seed, cells
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def chi2_band_of_mean(n, dof=3):
    """The 95 % band of the mean of n chi-square(dof) values: chi2(n dof) quantiles over n, by
    the Wilson-Hilferty approximation (exact to a few parts in a thousand for n dof >= 30)."""
    k = n * dof
    z = 1.959963984540054

    def quantile(sign):
        return k * (1.0 - 2.0 / (9.0 * k) + sign * z * math.sqrt(2.0 / (9.0 * k))) ** 3

    return quantile(-1) / n, quantile(+1) / n


def mean(values):
    values = [v for v in values if v is not None]
    return sum(values) / len(values) if values else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=200)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--rows", default="all-rows",
                        help="comma-separated row names (" + ",".join(r[0] for r in ROWS) + ")")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--calibration-seeds", type=int, default=10)
    parser.add_argument("--omniloc", default="")
    parser.add_argument("--out", default="consistency-matrix")
    args = parser.parse_args()
    omniloc = omniloc_binary(args.omniloc)
    rows = ROWS if args.rows == "all-rows" else [r for r in ROWS if r[0] in args.rows.split(",")]
    if not rows:
        sys.exit("consistency_matrix.py: no such rows: " + args.rows)
    os.makedirs(args.out, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix="omniloc-matrix-")
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    try:
        with multiprocessing.Pool(args.jobs) as pool:
            models = dict(pool.map(calibrate_odometry, [(omniloc, r, scratch, args.calibration_seeds)
                                                        for r in rows]))
            print(f"calibrated the odometry of {len(models)} truths", file=sys.stderr)
            tasks = [(omniloc, r, s, scratch, models[r[0]]) for r in rows for s in seeds]
            results = {}
            for done, (name, seed, cells) in enumerate(pool.imap_unordered(one_seed, tasks), 1):
                results.setdefault(name, {})[seed] = cells
                if done % 20 == 0 or done == len(tasks):
                    print(f"  {done} of {len(tasks)} runs", file=sys.stderr)
            calibrated = {name: open(path).read() for name, path in models.items()}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    low, high = chi2_band_of_mean(len(seeds))
    matrix = {"seeds": seeds, "final_nees_band_95": [low, high], "scenario": SCENARIO,
              "sensor_sets": [s for s, _ in SENSOR_SETS], "filters": FILTERS,
              "without_terms_config": os.path.relpath(WITHOUT_TERMS, ROOT), "rows": []}
    for name, label, options in rows:
        entry = {"name": name, "truth": label, "simulate": options,
                 "calibrated_odometry": calibrated[name], "cells": {}}
        for key in results[name][seeds[0]]:
            finals = [results[name][s][key][0] for s in seeds]
            overs = [results[name][s][key][1] for s in seeds]
            rmses = [results[name][s][key][2] for s in seeds]
            final = mean(finals)
            entry["cells"][key] = {"nees_final": final, "nees_over_time": mean(overs),
                                   "rmse_position_m": mean(rmses),
                                   "final_in_band": low <= final <= high}
        matrix["rows"].append(entry)
    with open(os.path.join(args.out, "matrix.json"), "w") as f:
        json.dump(matrix, f, indent=1)
    with open(os.path.join(args.out, "matrix.md"), "w") as f:
        f.write(markdown(matrix))
    print(markdown(matrix))


def markdown(matrix):
    low, high = matrix["final_nees_band_95"]
    head = "| truth differs by |"
    rule = "|---|"
    for sensors in matrix["sensor_sets"]:
        for filter_name in matrix["filters"]:
            head += f" {sensors}, {filter_name} terms |"
            rule += "---|"
    lines = [f"{len(matrix['seeds'])} seeds; each cell: final NEES / mean NEES over time "
             f"(3 is ideal); a final NEES outside its 95 % band ({low:.2f} to {high:.2f}) is "
             "in bold.", "", head, rule]
    for row in matrix["rows"]:
        line = f"| {row['truth']} |"
        for sensors in matrix["sensor_sets"]:
            for filter_name in matrix["filters"]:
                cell = row["cells"][f"{sensors}/{filter_name}"]
                final = f"{cell['nees_final']:.2f}"
                if not cell["final_in_band"]:
                    final = f"**{final}**"
                line += f" {final} / {cell['nees_over_time']:.2f} |"
        lines.append(line)
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
