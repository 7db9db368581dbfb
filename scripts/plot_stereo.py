#!/usr/bin/python3
"""Figures of docs/stereo-experiments.md: the thesis's Figs. 5.10 and 6.2-6.5 in simulation.

Usage: plot_stereo.py REPORT_DIR/stereo OUT_DIR
REPORT_DIR/stereo holds the CSV files `omniloc report` writes (fig5_10_cases.csv,
fig5_10_cloud.csv, fig6_2.csv, demo_tracks.csv, demo_truth.csv, landmarks.csv). Writes
stereo_fig5_10.png, stereo_fig6_2.png, stereo_fig6_3.png and stereo_fig6_4_6_5.png into OUT_DIR.
Needs Debian's python3-matplotlib (and numpy).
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


def track(tracks, name):
    """One estimate's columns (t, x, y, psi, ex, ey, epsi, sx, sy, spsi), NaN padding dropped."""
    ok = np.isfinite(tracks[f"{name}_t"])
    return {key: tracks[f"{name}_{key}"][ok] for key in
            ("t", "x", "y", "psi", "ex", "ey", "epsi", "sx", "sy", "spsi")}


def ellipse(x, y, cxx, cxy, cyy):
    """The 2-sigma ellipse of the covariance around (x, y): p + 2 L u, L L^T = C."""
    L = np.linalg.cholesky(np.array([[cxx, cxy], [cxy, cyy]]))
    a = np.linspace(0.0, 2.0 * np.pi, 129)
    pts = np.array([[x], [y]]) + 2.0 * L @ np.vstack([np.cos(a), np.sin(a)])
    return pts[0], pts[1]


def figure_5_10(src, out):
    cases = table(f"{src}/fig5_10_cases.csv")
    cloud = table(f"{src}/fig5_10_cloud.csv")
    ranges = sorted(set(cases["range"]))
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(ranges)))
    fig = plt.figure(figsize=(13, 6.5))
    grid = fig.add_gridspec(2, len(ranges) + 2)
    ax = fig.add_subplot(grid[:, :2])
    for k in range(len(cases["case"])):
        colour = colours[ranges.index(cases["range"][k])]
        mine = cloud["case"] == cases["case"][k]
        # The thesis's plane: lateral to the right (Cx = -y_camera), depth (Cy = x_camera) up.
        ax.scatter(-cloud["y"][mine], cloud["x"][mine], s=2, color=colour, alpha=0.35, lw=0)
        ex, ey = ellipse(cases["x"][k], cases["y"][k], cases["cov_xx"][k], cases["cov_xy"][k],
                         cases["cov_yy"][k])
        ax.plot(-ey, ex, color="black", lw=0.7)
    ax.scatter([0.0], [0.0], marker="^", color="tab:red", s=40, label="camera", zorder=3)
    ax.plot([], [], color="black", lw=0.9, label=r"2$\sigma$ ellipse of (5.4), V = 1 px$^2$")
    ax.scatter([], [], s=8, color=colours[-1], label="triangulated noisy pixels")
    ax.set_xlim(-4.0, 4.0)
    ax.set_ylim(-0.2, 7.5)
    ax.set_aspect("equal")
    ax.set_xlabel("lateral, to the right [m]")
    ax.set_ylabel("depth [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("1-5 m at -30, 0, +30 deg", fontsize=10)
    # Zoomed, one panel per range on the optical axis (top) and at +30 deg (bottom), in the
    # ray's own frame: the ellipses are ~100 times longer than wide, so the axes are not equal.
    for row, bearing in enumerate((0.0, np.radians(30.0))):
        for col, r in enumerate(ranges):
            k = np.flatnonzero((cases["range"] == r) & (np.abs(cases["bearing"] - bearing) < 1e-6))
            if not len(k):
                continue
            k = k[0]
            zoom = fig.add_subplot(grid[row, col + 2])
            along = np.array([cases["x"][k], cases["y"][k]]) / r
            across = np.array([-along[1], along[0]])
            mine = cloud["case"] == cases["case"][k]
            e = np.vstack([cloud["x"][mine] - cases["x"][k], cloud["y"][mine] - cases["y"][k]])
            zoom.scatter(1e3 * (across @ e), along @ e, s=2, color=colours[col], alpha=0.5, lw=0)
            ex, ey = ellipse(0.0, 0.0, cases["cov_xx"][k], cases["cov_xy"][k], cases["cov_yy"][k])
            ell = np.vstack([ex, ey])
            zoom.plot(1e3 * (across @ ell), along @ ell, color="black", lw=0.8)
            zoom.plot([0.0], [cases["mean_offset_along_ray"][k]], "x", color="tab:red", ms=7,
                      label="cloud's mean")
            zoom.plot([0.0], [0.0], "o", color="black", ms=3)
            half = 3.0 * np.sqrt(along @ np.array([[cases["cov_xx"][k], cases["cov_xy"][k]],
                                                   [cases["cov_xy"][k], cases["cov_yy"][k]]]) @ along)
            zoom.set_ylim(-half, 1.6 * half)
            zoom.set_title(f"{r:.0f} m, {np.degrees(bearing):.0f} deg: "
                           f"{100 * cases['coverage'][k]:.1f} %", fontsize=8)
            zoom.tick_params(labelsize=7)
            zoom.grid(alpha=0.3)
            if row == 1:
                zoom.set_xlabel("across the ray [mm]", fontsize=8)
            if col == 0:
                zoom.set_ylabel("along the ray [m]", fontsize=8)
                if row == 0:
                    zoom.legend(loc="upper left", fontsize=7)
    fig.suptitle("Fig. 5.10: triangulation uncertainty; % of the draws inside the ellipse "
                 "(86.5 % expected)")
    fig.tight_layout()
    fig.savefig(f"{out}/stereo_fig5_10.png", dpi=110)


def figure_6_2(src, out):
    tracks = table(f"{src}/fig6_2.csv")
    fig, ax = plt.subplots(figsize=(8, 4))
    for name, colour, text in (("kept", "tab:red", "wrong pose kept"),
                               ("corrected", "tab:blue", "initialised from the landmarks")):
        t = track(tracks, name)
        ax.plot(t["t"], np.hypot(t["ex"], t["ey"]), color=colour, lw=1.0, label=text)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [m]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Fig. 6.2: a start 0.5 m and 10 deg off, stated to 1 cm (augmented filter)")
    fig.tight_layout()
    fig.savefig(f"{out}/stereo_fig6_2.png", dpi=110)


NAMES = (("odometry", "tab:red", "odometry alone"),
         ("odometry_gyro", "tab:orange", "odometry + gyro"),
         ("stereo_augmented", "tab:blue", "+ stereo, augmented filter"),
         ("stereo_map", "tab:green", "+ stereo, map filter"))


def figure_6_3(src, out):
    tracks = table(f"{src}/demo_tracks.csv")
    truth = table(f"{src}/demo_truth.csv")
    marks = table(f"{src}/landmarks.csv")
    fig, ax = plt.subplots(figsize=(7, 6.5))
    ax.plot(truth["x"], truth["y"], color="0.3", lw=2.0, label="truth")
    for name, colour, text in NAMES:
        t = track(tracks, name)
        ax.plot(t["x"], t["y"], color=colour, lw=0.9, label=text,
                ls="--" if name.startswith("stereo") else "-")
    ax.scatter(marks["x"], marks["y"], marker="s", color="black", s=30, label="landmarks")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="center", fontsize=8)  # the room's middle: no track or landmark there
    ax.set_title("Fig. 6.3: the stereo demo")
    fig.tight_layout()
    fig.savefig(f"{out}/stereo_fig6_3.png", dpi=110)


def figure_6_4_6_5(src, out):
    tracks = table(f"{src}/demo_tracks.csv")
    fig, (ax_p, ax_h) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for name, colour, text in (NAMES[0], NAMES[2]):
        t = track(tracks, name)
        ax_p.plot(t["t"], np.hypot(t["ex"], t["ey"]), color=colour, lw=1.0, label=text)
        ax_p.plot(t["t"], 2.0 * np.hypot(t["sx"], t["sy"]), color=colour, lw=0.8, ls="--",
                  label=r"$2\sqrt{\sigma_x^2+\sigma_y^2}$")
        ax_h.plot(t["t"], np.degrees(t["epsi"]), color=colour, lw=1.0, label=text)
        ax_h.fill_between(t["t"], -2.0 * np.degrees(t["spsi"]), 2.0 * np.degrees(t["spsi"]),
                          color=colour, alpha=0.15, lw=0, label=r"$\pm 2\sigma_\psi$")
    ax_p.set_ylabel("position error [m]")
    ax_p.set_yscale("log")
    ax_p.grid(alpha=0.3, which="both")
    ax_p.legend(loc="upper left", fontsize=8, ncol=2)
    ax_p.set_title("Fig. 6.4: position error (true - estimate)")
    ax_h.set_ylabel("heading error [deg]")
    ax_h.set_xlabel("t [s]")
    ax_h.grid(alpha=0.3)
    ax_h.legend(loc="upper left", fontsize=8, ncol=2)
    ax_h.set_title("Fig. 6.5: heading error (true - estimate)")
    fig.tight_layout()
    fig.savefig(f"{out}/stereo_fig6_4_6_5.png", dpi=110)


def main():
    src, out = sys.argv[1], sys.argv[2]
    figure_5_10(src, out)
    figure_6_2(src, out)
    figure_6_3(src, out)
    figure_6_4_6_5(src, out)


if __name__ == "__main__":
    main()
