#!/usr/bin/python3
"""The figures of `omniloc report` (docs/report.md), drawn with Debian's python3-matplotlib.

Usage: report_figures.py REPORT_DIR [--jobs N] [--only ID,ID]

Reads what `omniloc report` wrote into REPORT_DIR (results.json, data/*.csv, stereo/*.csv) and
writes one PNG per figure into REPORT_DIR/figures: fig2_3.png ... (the ids of
apps/omniloc/report_page.cpp). The report embeds them in index.html. The captions, with the
thesis's numbering, are the page's; each figure here has axes with units, a legend and, for
trajectories, equal axes. Exit status 1 when any figure failed (the others are still drawn).
"""
import argparse
import csv
import json
import multiprocessing
import os
import sys
import traceback

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_stereo  # noqa: E402  (Figs. 5.10, 6.2-6.5: the stereo experiments' own plots)

DPI = 100
METHODS = (("averaging", "tab:red", "averaging (2.5), the thesis's dd"),
           ("lsq", "tab:blue", "least squares (2.3)"))
SETS = (("odometry", "tab:red", "odometry"),
        ("odometry_gyro", "tab:orange", "odometry + gyro"),
        ("odometry_gyro_tracker", "tab:blue", "odometry + gyro + tracker"))


def rows(path):
    """A CSV file as a list of dicts (strings)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def columns(path, keys, where=None):
    """Float columns of the rows of `path` that satisfy `where` (a dict of column -> text)."""
    selected = [r for r in rows(path) if not where or all(r[k] == v for k, v in where.items())]
    return {k: np.array([float(r[k]) for r in selected]) for k in keys}


def finish(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figures", name + ".png"), dpi=DPI)
    plt.close(fig)


def ellipse(x, y, cxx, cxy, cyy, k=2.0):
    """The k-sigma ellipse of a 2x2 covariance around (x, y)."""
    w, v = np.linalg.eigh(np.array([[cxx, cxy], [cxy, cyy]]))
    a = np.linspace(0.0, 2.0 * np.pi, 65)
    pts = v @ (k * np.sqrt(np.maximum(w, 0.0))[:, None] * np.vstack([np.cos(a), np.sin(a)]))
    return x + pts[0], y + pts[1]


# ------------------------------------------------------------------------------------------
# Chapter 2


def fig2_3(out, results):
    path = os.path.join(out, "data", "fig2_3.csv")
    cases = list(dict.fromkeys(r["case"] for r in rows(path)))
    fig, axes = plt.subplots(2, 2, figsize=(11, 10))
    for ax, case in zip(axes.flat, cases):
        truth = columns(path, ("x", "y"), {"case": case, "track": "truth"})
        ax.plot(truth["x"], truth["y"], color="black", lw=2.0, label="truth")
        for method, colour, text in METHODS:
            est = columns(path, ("x", "y"), {"case": case, "track": method})
            ax.plot(est["x"], est["y"], color=colour, lw=1.1, label=text)
            ax.plot(est["x"][-1], est["y"][-1], "x", color=colour, ms=9)
        ax.plot(truth["x"][0], truth["y"][0], "o", color="black", ms=6, label="start")
        ax.plot(truth["x"][-1], truth["y"][-1], "s", color="black", ms=6, mfc="none",
                label="true end")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(alpha=0.3)
        wheels, radius, direction = case.split("-")  # "iwc-r1.75-ccw"
        ax.set_title(f"{wheels.upper()}, R = {radius[1:]} m, {direction}")
        ax.legend(loc="center", fontsize=8)
    fig.suptitle("Fig. 2.3: estimated trajectories, first run of each case (x: estimated end)")
    finish(fig, out, "fig2_3")


def fig2_4(out, results):
    path = os.path.join(out, "data", "fig2_4.csv")
    fig, ax = plt.subplots(figsize=(10, 5))
    styles = (("truth", "black", 2.0, "truth"),) + tuple(
        (m, c, 1.1, "odometry, " + t) for m, c, t in METHODS) + (
        ("gyro", "tab:green", 1.1, "gyro, integrated (drift from the standstill, 1/Kg)"),)
    for track, colour, lw, text in styles:
        d = columns(path, ("t", "psi"), {"track": track})
        ax.plot(d["t"], np.degrees(np.unwrap(d["psi"])), color=colour, lw=lw, label=text)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("heading psi [deg]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=9)
    ax.set_title("Fig. 2.4: heading of the odometry against the gyro, IWC circle R = 1.75 m ccw")
    finish(fig, out, "fig2_4")


# ------------------------------------------------------------------------------------------
# Chapter 3


def fig3_1(out, results):
    r = columns(os.path.join(out, "data", "fig3_1.csv"), ("residual",))["residual"]
    info = results["chapter_3_figures"]["figure_3_1"]
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.hist(r, bins=80, density=True, color="tab:blue", alpha=0.6,
            label=f"drift-compensated readings ({len(r)})")
    s = np.sqrt(info["sigma2"])
    x = np.linspace(-4.5 * s, 4.5 * s, 400)
    ax.plot(x, np.exp(-0.5 * (x / s) ** 2) / (s * np.sqrt(2 * np.pi)), color="tab:red", lw=2,
            label=rf"Gaussian, $\sigma^2$ = {info['sigma2']:.3e} (rad/s)$^2$")
    st = np.sqrt(info["thesis_sigma2"])
    ax.plot(x, np.exp(-0.5 * (x / st) ** 2) / (st * np.sqrt(2 * np.pi)), color="black", lw=1,
            ls="--", label=rf"thesis's $\sigma^2$ = {info['thesis_sigma2']:.3e}")
    ax.set_xlabel("gyro rate less drift [rad/s]")
    ax.set_ylabel("density [1/(rad/s)]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    ax.set_title("Fig. 3.1: gyro readings at rest, drift removed (3.17)")
    finish(fig, out, "fig3_1")


def fig3_2(out, results):
    d = columns(os.path.join(out, "data", "fig3_2.csv"),
                ("i", "j", "x_true", "y_true", "x_measured", "y_measured"))
    dx = d["x_measured"] - d["x_true"]
    dy = d["y_measured"] - d["y_true"]
    gain = 10.0
    mx, my = d["x_true"] + gain * dx, d["y_true"] + gain * dy
    fig, ax = plt.subplots(figsize=(8, 8))
    for key, other in (("i", "j"), ("j", "i")):
        for v in np.unique(d[key]):
            sel = d[key] == v
            order = np.argsort(d[other][sel])
            ax.plot(d["x_true"][sel][order], d["y_true"][sel][order], color="0.75", lw=0.8,
                    label="true grid" if (key, v) == ("i", 0) else None)
            ax.plot(mx[sel][order], my[sel][order], color="tab:red", lw=1.2,
                    label=f"readings (isolines), distortion x {gain:.0f}"
                    if (key, v) == ("i", 0) else None)
    ax.plot(mx, my, ".", color="tab:red", ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.2)
    ax.legend(loc="upper right", fontsize=9, framealpha=0.9)
    ax.set_title("Fig. 3.2: isolines of the tracker's readings over the surveyed grid")
    finish(fig, out, "fig3_2")


def fig3_3(out, results):
    path = os.path.join(out, "data", "fig3_3.csv")
    truth = columns(path, ("t", "x", "y"), {"track": "truth"})
    fig, (ax, ax_e) = plt.subplots(1, 2, figsize=(13, 6))
    ax.plot(truth["x"], truth["y"], color="black", lw=1.0, label="actual path (truth)", zorder=3)
    delay = 0.18
    for kind, colour, text in (("raw", "tab:red", "tracker before calibration"),
                               ("corrected", "tab:blue", "tracker after calibration")):
        f = columns(path, ("t", "x", "y"), {"track": kind})
        ax.plot(f["x"], f["y"], ".", color=colour, ms=2, label=text)
        tx = np.interp(f["t"] - delay, truth["t"], truth["x"])
        ty = np.interp(f["t"] - delay, truth["t"], truth["y"])
        ax_e.plot(f["t"], 1e3 * np.hypot(f["x"] - tx, f["y"] - ty), ".", color=colour, ms=2,
                  label=text)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9, markerscale=5)
    ax.set_title("fixes on the circle")
    ax_e.set_xlabel("t [s] (arrival)")
    ax_e.set_ylabel("|fix - truth when measured| [mm]")
    ax_e.set_yscale("log")
    ax_e.grid(alpha=0.3, which="both")
    ax_e.legend(fontsize=9, markerscale=5)
    ax_e.set_title("error of each fix")
    fig.suptitle("Fig. 3.3: tracker before and after calibration")
    finish(fig, out, "fig3_3")


# ------------------------------------------------------------------------------------------
# Chapter 6


def fig6_1(out, results):
    pts = results["figure_6_1"]
    rate = np.array([p["tracker_rate"] for p in pts])
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(rate, [1e3 * p["mean_rmse_position"] for p in pts], "o-", color="tab:blue",
            label="position RMSE over the run")
    ax.plot(rate, [1e3 * p["mean_end_position"] for p in pts], "s--", color="tab:orange",
            label="end position error")
    ax.set_xscale("log")
    ax.set_xticks(rate)
    ax.set_xticklabels([f"{r:g}" for r in rate])
    ax.set_xlabel("tracker update rate [Hz]")
    ax.set_ylabel("position error [mm]")
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title("Fig. 6.1: position error against the tracker rate (mean over the runs)")
    finish(fig, out, "fig6_1")


def stereo(name, draw):
    """A plot of scripts/plot_stereo.py, into figures/ under its own name."""
    def run(out, results):
        draw(os.path.join(out, "stereo"), os.path.join(out, "figures"))
    run.__name__ = name
    return run


# ------------------------------------------------------------------------------------------
# Beyond the thesis


def fusion(out, name):
    return columns(os.path.join(out, "data", "fusion_tracks.csv"),
                   ("t", "x", "y", "psi", "ex", "ey", "epsi", "cov_xx", "cov_xy", "cov_yy",
                    "cov_psipsi", "nees"), {"set": name})


def error_time(out, results):
    fig, axes = plt.subplots(3, 3, figsize=(14, 10), sharex=True)
    for col, (name, colour, text) in enumerate(SETS):
        d = fusion(out, name)
        for row, (key, cov, scale, unit) in enumerate((("ex", "cov_xx", 1e3, "mm"),
                                                       ("ey", "cov_yy", 1e3, "mm"),
                                                       ("epsi", "cov_psipsi", 180 / np.pi,
                                                        "deg"))):
            ax = axes[row, col]
            two_sigma = 2.0 * np.sqrt(np.maximum(d[cov], 0.0)) * scale
            ax.fill_between(d["t"], -two_sigma, two_sigma, color=colour, alpha=0.2, lw=0,
                            label=r"$\pm 2\sigma$ of the filter")
            ax.plot(d["t"], d[key] * scale, color=colour, lw=1.0, label="error (true - estimate)")
            ax.axhline(0.0, color="0.5", lw=0.5)
            ax.grid(alpha=0.3)
            ax.set_ylabel(f"{key.replace('e', 'e_', 1)} [{unit}]")
            if row == 0:
                ax.set_title(text)
            if row == 2:
                ax.set_xlabel("t [s]")
            ax.legend(loc="upper left", fontsize=7)
    fig.suptitle("Error against time with the filter's 2 sigma (Table 6.2a's case, world frame)")
    finish(fig, out, "error_time")


def nees_time(out, results):
    lo, hi = results["beyond_thesis"]["over_time"]["nees_band"]
    fig, axes = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    for ax, (name, colour, text) in zip(axes, SETS):
        d = fusion(out, name)
        ok = np.isfinite(d["nees"]) & (d["nees"] > 0)
        ax.semilogy(d["t"][ok], d["nees"][ok], color=colour, lw=0.8, label=f"NEES, {text}")
        ax.axhspan(lo, hi, color="tab:green", alpha=0.12,
                   label=f"95 % chi-square band, 3 dof [{lo:.2f}, {hi:.2f}]")
        ax.axhline(3.0, color="tab:green", lw=0.8, ls="--", label="expected 3")
        ax.set_ylabel("NEES [-]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("NEES against time with its chi-square band (Table 6.2a's case)")
    finish(fig, out, "nees_time")


def ellipses(out, results):
    truth = columns(os.path.join(out, "data", "fig3_3.csv"), ("t", "x", "y"), {"track": "truth"})
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.5))
    for ax, (name, colour, text) in zip(axes, SETS[:2]):
        d = fusion(out, name)
        ax.plot(truth["x"], truth["y"], color="black", lw=1.5, label="truth")
        ax.plot(d["x"], d["y"], color=colour, lw=1.0, label=f"estimate, {text}")
        shown = False
        for k in range(0, len(d["t"]), 50):  # every 5 s on the 0.1 s grid
            if d["cov_xx"][k] <= 0.0:
                continue
            ex, ey = ellipse(d["x"][k], d["y"][k], d["cov_xx"][k], d["cov_xy"][k], d["cov_yy"][k])
            ax.plot(ex, ey, color=colour, lw=0.8, label=None if shown else r"2$\sigma$ ellipse")
            shown = True
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(alpha=0.3)
        ax.legend(loc="center", fontsize=9)
        ax.set_title(text)
    fig.suptitle("Covariance ellipses along the trajectory, every 5 s (Table 6.2a's case)")
    finish(fig, out, "ellipses")


def delay(out, results):
    fig, ax = plt.subplots(figsize=(10, 5))
    for name, colour, text in (("odometry_gyro_tracker", "tab:blue", "delay compensated (180 ms)"),
                               ("no_delay_compensation", "tab:red", "fixes used on arrival")):
        d = fusion(out, name)
        ax.semilogy(d["t"], 1e3 * np.maximum(np.hypot(d["ex"], d["ey"]), 1e-6), color=colour,
                    lw=1.0, label=text)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [mm]")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title("Tracker delay compensated or not: odometry + gyro + tracker")
    finish(fig, out, "delay")


FIGURES = {f.__name__: f for f in (
    fig2_3, fig2_4, fig3_1, fig3_2, fig3_3, fig6_1,
    stereo("stereo_fig5_10", plot_stereo.figure_5_10),
    stereo("stereo_fig6_2", plot_stereo.figure_6_2),
    stereo("stereo_fig6_3", plot_stereo.figure_6_3),
    stereo("stereo_fig6_4_6_5", plot_stereo.figure_6_4_6_5),
    error_time, nees_time, ellipses, delay)}


def draw(job):
    name, out = job
    with open(os.path.join(out, "results.json")) as f:
        results = json.load(f)
    try:
        FIGURES[name](out, results)
        return name, None
    except Exception:  # one broken figure must not cost the others
        return name, traceback.format_exc()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report_dir")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", default="", help="comma-separated figure ids")
    args = parser.parse_args()
    os.makedirs(os.path.join(args.report_dir, "figures"), exist_ok=True)
    names = [n for n in args.only.split(",") if n] or list(FIGURES)
    jobs = [(n, args.report_dir) for n in names]
    if args.jobs > 1:
        with multiprocessing.Pool(min(args.jobs, len(jobs))) as pool:
            done = pool.map(draw, jobs)
    else:
        done = [draw(j) for j in jobs]
    failed = [(n, e) for n, e in done if e]
    for name, error in failed:
        print(f"report_figures.py: {name} failed:\n{error}", file=sys.stderr)
    print(f"report_figures.py: {len(done) - len(failed)} of {len(done)} figures drawn",
          file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
