"""Fixtures of the Python tests: the CLI (OMNILOC_CLI, set by CTest, else the release build's)
and runs it simulated, so that every binding is checked against the command line."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def cli_path():
    path = os.environ.get("OMNILOC_CLI") or str(REPO / "build" / "release" / "omniloc")
    if not os.access(path, os.X_OK):
        pytest.skip("the omniloc CLI is not built (set OMNILOC_CLI)")
    return path


def run_cli(*args, expect=0):
    """Runs `omniloc ARGS...`; returns the completed process (stdout, stderr as text)."""
    done = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True,
                          check=False)
    assert done.returncode == expect, (
        f"omniloc {' '.join(map(str, args))} exited {done.returncode}:\n{done.stderr}")
    return done


def load_csv(path):
    """A run file's rows as a 2-D array (numpy's own reader: what a user would do)."""
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def write_csv(path, header, rows, integer_columns=()):
    """Rows with every digit (repr: the shortest text that reads back as the same double)."""
    lines = [header]
    for row in rows:
        lines.append(",".join(str(int(v)) if i in integer_columns else repr(float(v))
                              for i, v in enumerate(row)))
    pathlib.Path(path).write_text("\n".join(lines) + "\n")


def cli_estimate(run_dir, out, *options):
    run_cli("estimate", run_dir, *options, "--out", out)
    return load_csv(out)


def cli_evaluate(run_dir, estimate_file):
    return json.loads(run_cli("evaluate", run_dir, estimate_file, "--json").stdout)


@pytest.fixture(scope="session")
def fused_run(tmp_path_factory):
    """A circle with odometry, gyro and tracker, simulated and estimated by the CLI."""
    run = tmp_path_factory.mktemp("fused") / "run"
    run_cli("simulate", "--scenario", "circle", "--radius", "1.75", "--sensors",
            "odometry,gyro,tracker", "--seed", "3", "--out", run)
    return run


@pytest.fixture(scope="session")
def odometry_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("odometry") / "run"
    run_cli("simulate", "--scenario", "figure8", "--wheels", "awc", "--seed", "5", "--out", run)
    return run


@pytest.fixture(scope="session")
def stereo_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("stereo") / "run"
    run_cli("simulate", "--scenario", "stereo-demo", "--sensors", "odometry,gyro,stereo",
            "--seed", "2", "--out", run)
    return run


def _twist_and_landmarks(truth, landmarks, mount):
    """A twist log (zero-order hold between truth samples) and range-bearing sightings of
    the map from a known trajectory: a robot that logs v and omega, made up in numpy."""
    t, x, y, psi = truth.T
    dt = np.diff(t)
    dpsi = np.angle(np.exp(1j * np.diff(psi)))
    c, s = np.cos(psi[:-1]), np.sin(psi[:-1])
    vx = (c * np.diff(x) + s * np.diff(y)) / dt
    vy = (-s * np.diff(x) + c * np.diff(y)) / dt
    twist = np.column_stack([t[:-1], vx, vy, dpsi / dt])
    rows = []
    rng = np.random.default_rng(7)
    for k in range(0, len(t), 25):  # 5 Hz at 125 Hz truth
        sx = x[k] + np.cos(psi[k]) * mount[0] - np.sin(psi[k]) * mount[1]
        sy = y[k] + np.sin(psi[k]) * mount[0] + np.cos(psi[k]) * mount[1]
        for lid, lx, ly in landmarks:
            r = np.hypot(lx - sx, ly - sy)
            if r > 4.0:
                continue
            b = np.angle(np.exp(1j * (np.arctan2(ly - sy, lx - sx) - psi[k] - mount[2])))
            rows.append([t[k], lid, r + rng.normal(0, 0.02), b + rng.normal(0, 0.005)])
    return twist, np.array(rows)


@pytest.fixture(scope="session")
def twist_run(tmp_path_factory, fused_run):
    """A run of a robot that logs v and omega and sees mapped landmarks (run-format.md), made
    from the fused run's truth, with no initial pose: the landmarks give it."""
    run = tmp_path_factory.mktemp("twist") / "run"
    run.mkdir()
    truth = load_csv(fused_run / "groundtruth.csv")
    landmarks = np.array([[1, 1.0, 1.0], [2, 4.0, 1.0], [3, 4.0, 4.0], [4, 1.0, 4.0],
                          [5, 2.5, 0.2], [7, 2.5, 4.8]])
    twist, sightings = _twist_and_landmarks(truth, landmarks, (0.1, 0.0, 0.0))
    (run / "run.yaml").write_text(
        "odometry: twist\nsensors: [twist, landmarks]\n"
        "landmark_sensor:\n  mount: [0.1, 0.0, 0.0]\n  range_std: 0.02\n  bearing_std: 0.005\n")
    write_csv(run / "twist.csv", "t,vx,vy,omega", twist)
    write_csv(run / "landmark_obs.csv", "t,id,range,bearing", sightings, integer_columns=(1,))
    write_csv(run / "landmarks.csv", "id,x,y", landmarks, integer_columns=(0,))
    write_csv(run / "groundtruth.csv", "t,x,y,psi", truth)
    return run


def max_difference(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, f"shapes differ: {a.shape} vs {b.shape}"
    return float(np.max(np.abs(a - b))) if a.size else 0.0
