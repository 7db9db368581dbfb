"""The simulator and the run-directory reader: round trips, and the CLI's files."""

import numpy as np
import pytest

import omniloc
from conftest import load_csv, run_cli

STREAMS = ("odometry", "gyro", "tracker", "twist", "landmark_obs", "landmarks", "stereo",
           "stereo_truth", "groundtruth")


def assert_same_run(a, b):
    for key in STREAMS:
        if a[key] is None or b[key] is None:
            assert a[key] is None and b[key] is None, key
        else:
            assert a[key].shape == b[key].shape, key
            assert np.array_equal(a[key], b[key]), key  # every digit: the files round-trip
    for key in ("source", "platform", "sensors", "tracker_calibration", "twist_parameters",
                "landmark_sensor", "stereo_camera", "info"):
        assert a[key] == b[key], key
    if a["initial_pose"] is None:
        assert b["initial_pose"] is None
    else:
        assert np.array_equal(a["initial_pose"], b["initial_pose"])


@pytest.mark.parametrize("kwargs", [
    dict(scenario="circle", radius=1.75, sensors="odometry,gyro,tracker", seed=3),
    dict(scenario="straight", length=2.0, wheels="awc", noise="random", seed=11),
    dict(scenario="waypoints", waypoints=[[1.0, 2.5], [2.0, 3.0], [3.0, 2.5]],
         sensors=["odometry", "gyro"], set={"gyro.scale": 1.0, "odometry.variance_basis": 2e-4}),
    dict(scenario="stereo-demo", sensors="odometry,gyro,stereo", seed=2),
    dict(scenario="standstill", duration=30.0, sensors="gyro", seed=4),
], ids=["fused", "awc-straight", "waypoints-set", "stereo", "standstill"])
def test_simulate_then_read_run_round_trips(tmp_path, kwargs):
    written = omniloc.simulate(**kwargs, out=tmp_path / "run")
    assert written["dir"] == str(tmp_path / "run")
    read = omniloc.read_run(tmp_path / "run")
    assert_same_run(written, read)
    # The same arguments give the same run, written or not (one seeded stream per sensor).
    assert_same_run(omniloc.simulate(**kwargs), read)


def test_simulate_equals_the_cli(tmp_path):
    run_cli("simulate", "--scenario", "figure8", "--radius", "1.2", "--speed", "0.25",
            "--direction", "cw", "--sensors", "odometry,gyro,tracker", "--noise", "random",
            "--seed", "9", "--set", "tracker.rate=20", "--out", tmp_path / "cli")
    run = omniloc.simulate("figure8", radius=1.2, speed=0.25, direction="cw",
                           sensors="odometry,gyro,tracker", noise="random", seed=9,
                           set=["tracker.rate=20"])
    for name, key in [("odometry", "odometry"), ("gyro", "gyro"), ("tracker", "tracker"),
                      ("groundtruth", "groundtruth")]:
        assert np.array_equal(load_csv(tmp_path / "cli" / f"{name}.csv"), run[key]), name
    assert run["info"]["seed"] == 9 and run["info"]["truth"]["tracker"]["rate"] == 20
    assert_same_run(omniloc.read_run(tmp_path / "cli"), run)


def test_simulate_config_dict_and_file(tmp_path):
    config = tmp_path / "truth.yaml"
    config.write_text("odometry:\n  variance_basis: 3.0e-4\n")
    a = omniloc.simulate("straight", config=config, seed=2)
    b = omniloc.simulate("straight", config={"odometry": {"variance_basis": 3.0e-4}}, seed=2)
    c = omniloc.simulate("straight", seed=2)
    assert np.array_equal(a["odometry"], b["odometry"])
    assert not np.array_equal(a["odometry"], c["odometry"])
    assert a["info"]["truth"]["odometry"]["variance_basis"] == 3.0e-4


def test_read_run_layout(fused_run):
    run = omniloc.read_run(fused_run)
    assert run["source"] == "wheels"
    assert run["sensors"] == ["odometry", "gyro", "tracker"]
    assert run["odometry"].shape[1] == 9 and run["gyro"].shape[1] == 2
    assert run["tracker"].shape[1] == 3 and run["groundtruth"].shape[1] == 4
    assert np.array_equal(run["odometry"], load_csv(fused_run / "odometry.csv"))
    assert list(run["initial_pose"]) == [2.5, 0.75, 0.0]
    assert run["platform"]["name"] == "thesis" and len(run["platform"]["modules"]) == 4
    assert run["info"]["seed"] == 3 and run["info"]["scenario"]["kind"] == "circle"
    assert isinstance(run["info"]["wheels"], str)
    assert run["tracker_calibration"]["interpolation"] in ("bilinear", "curvature")
    assert run["twist"] is None and run["stereo"] is None


def test_read_run_twist(twist_run):
    run = omniloc.read_run(twist_run)
    assert run["source"] == "twist" and run["platform"] is None and run["odometry"] is None
    assert run["sensors"] == ["twist", "landmarks"]
    assert run["twist"].shape[1] == 4 and run["landmark_obs"].shape[1] == 4
    assert run["landmarks"][:, 0].tolist() == [1, 2, 3, 4, 5, 7]
    assert run["landmark_sensor"] == {"mount": [0.1, 0.0, 0.0], "range_std": 0.02,
                                      "bearing_std": 0.005}


def test_estimate_files_round_trip(fused_run, tmp_path):
    result = omniloc.estimate(omniloc.read_run(fused_run), sensors="odometry")
    omniloc.write_estimate(tmp_path / "e.csv", result)
    back = omniloc.read_estimate(tmp_path / "e.csv")
    for key in ("t", "pose", "covariance"):
        assert np.array_equal(back[key], result[key]), key
    assert np.array_equal(load_csv(tmp_path / "e.csv"), omniloc.estimate_columns(result))
    omniloc.write_estimate(tmp_path / "e.tum", result, format="tum")
    tum = np.loadtxt(tmp_path / "e.tum")
    assert tum.shape == (len(result["t"]), 8)
    assert np.array_equal(tum[:, 0], result["t"])
