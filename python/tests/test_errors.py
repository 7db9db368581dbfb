"""Bad input: clear Python exceptions (ValueError with the C++ message), and non-finite samples
rejected and counted as the CLI does."""

import shutil

import numpy as np
import pytest

import omniloc
from conftest import cli_estimate, load_csv, max_difference, run_cli, write_csv


@pytest.fixture()
def arrays(fused_run):
    return {name: load_csv(fused_run / f"{name}.csv") for name in ("odometry", "gyro", "tracker")}


def damaged_copy(fused_run, tmp_path, arrays):
    """The fused run with a NaN in a row of each stream, written as the CLI reads it."""
    run = tmp_path / "damaged"
    run.mkdir()
    for name in ("run.yaml", "tracker_calibration.yaml"):
        shutil.copy(fused_run / name, run / name)
    headers = {"odometry": (fused_run / "odometry.csv").read_text().split("\n", 1)[0],
               "gyro": "t,rate", "tracker": "t,x,y"}
    damaged = {k: v.copy() for k, v in arrays.items()}
    damaged["odometry"][3000, 2] = np.nan   # steer_1
    damaged["odometry"][3001, 0] = np.inf   # t
    damaged["gyro"][2500, 1] = np.nan
    damaged["tracker"][700, 2] = -np.inf
    for name, rows in damaged.items():
        write_csv(run / f"{name}.csv", headers[name], rows)
    return run, damaged


def test_non_finite_samples_are_rejected_and_counted_as_the_cli(fused_run, tmp_path, arrays):
    run, damaged = damaged_copy(fused_run, tmp_path, arrays)
    cli = cli_estimate(run, tmp_path / "estimate.csv")
    stderr = run_cli("estimate", run, "--out", tmp_path / "e2.csv").stderr
    assert "2 rejected (non-finite)" in stderr
    result = omniloc.estimate(omniloc.read_run(run))
    assert max_difference(omniloc.estimate_columns(result), cli) <= 1e-12
    from_arrays = omniloc.estimate(**damaged, initial_pose=(2.5, 0.75, 0.0),
                                   tracker_calibration=run / "tracker_calibration.yaml")
    assert max_difference(omniloc.estimate_columns(from_arrays), cli) <= 1e-12
    c = result["counters"]
    assert c["odometry"]["rejected_non_finite"] == 2
    assert c["gyro"]["rejected_non_finite"] == 1
    assert c["tracker"]["rejected_non_finite"] == 1
    assert from_arrays["counters"] == c


def test_strict_refuses_non_finite_values_as_the_cli(fused_run, tmp_path, arrays):
    run, damaged = damaged_copy(fused_run, tmp_path, arrays)
    failed = run_cli("estimate", run, "--strict", "--out", tmp_path / "e.csv", expect=1)
    assert "non-finite value (--strict)" in failed.stderr
    with pytest.raises(ValueError, match=r"odometry: row 3000, column 2 \(steer_1\): non-finite"):
        omniloc.estimate(**damaged, strict=True)
    with pytest.raises(ValueError, match=r"gyro: row 2500, column 1 \(rate\): non-finite"):
        omniloc.estimate(odometry=arrays["odometry"], gyro=damaged["gyro"], strict=True)


def test_time_going_back_is_an_error_as_in_the_cli(fused_run, tmp_path, arrays):
    odometry = arrays["odometry"].copy()
    odometry[[10, 11]] = odometry[[11, 10]]
    run = tmp_path / "back"
    run.mkdir()
    shutil.copy(fused_run / "run.yaml", run / "run.yaml")
    write_csv(run / "odometry.csv", (fused_run / "odometry.csv").read_text().split("\n", 1)[0],
              odometry)
    failed = run_cli("estimate", run, "--sensors", "odometry", "--out", tmp_path / "e.csv",
                     expect=1)
    assert "does not increase" in failed.stderr
    with pytest.raises(ValueError, match=r"odometry: row 11, column 0 \(t\): time .* does not increase"):
        omniloc.estimate(odometry=odometry)
    with pytest.raises(omniloc.InputError, match="does not increase") as caught:
        omniloc.read_run(run)
    assert isinstance(caught.value, ValueError)
    assert "odometry.csv:" in str(caught.value)  # the C++ message: file, line, column


@pytest.mark.parametrize("change,message", [
    (lambda a: a[:, :7], r"odometry \(the platform has 4 modules\): expected an array of shape "
                         r"\(N, 9\) with columns t, drive_1, steer_1, .*got shape \(\d+, 7\)"),
    (lambda a: a[:, 0], r"expected an array of shape \(N, 9\).*got shape \(\d+,\)"),
    (lambda a: a[None], r"got shape \(1, \d+, 9\)"),
    (lambda a: a.astype(str), r"got an array of dtype <U"),
    (lambda a: [[0.0, 1.0], [1.0, 2.0, 3.0]], r"ragged or non-numeric"),
])
def test_wrong_arrays_are_value_errors(arrays, change, message):
    with pytest.raises(ValueError, match=message):
        omniloc.estimate(odometry=change(arrays["odometry"]))


def test_other_array_errors(arrays, twist_run):
    with pytest.raises(ValueError, match=r"gyro: expected an array of shape \(N, 2\) with columns t, rate"):
        omniloc.estimate(odometry=arrays["odometry"], gyro=arrays["tracker"])
    with pytest.raises(ValueError, match=r"tracker: expected an array of shape \(N, 3\)"):
        omniloc.estimate(odometry=arrays["odometry"], tracker=arrays["gyro"])
    with pytest.raises(ValueError, match="or twist .* is required"):
        omniloc.estimate(gyro=arrays["gyro"])
    with pytest.raises(ValueError, match="not both"):
        omniloc.estimate(odometry=arrays["odometry"], twist=np.zeros((3, 4)))
    run = omniloc.read_run(twist_run)
    obs = run["landmark_obs"].copy()
    obs[5, 1] = 1.5
    with pytest.raises(ValueError, match=r"landmark_obs: row 5 \(id\): '1.5' is not an integer"):
        omniloc.estimate(run, landmark_obs=obs)
    with pytest.raises(ValueError, match="landmarks: the map"):
        omniloc.estimate(twist=run["twist"], landmark_obs=run["landmark_obs"])
    duplicate = np.vstack([run["landmarks"], run["landmarks"][:1]])
    with pytest.raises(ValueError, match="appears twice"):
        omniloc.estimate(run, landmarks=duplicate)
    # An empty stream is no samples, not an error.
    result = omniloc.estimate(odometry=arrays["odometry"], gyro=np.empty((0, 2)))
    assert result["counters"]["gyro"]["accepted"] == 0


def test_option_errors_keep_the_cpp_message(arrays):
    odometry = arrays["odometry"]
    with pytest.raises(ValueError, match="sensor 'sonar' is not supported"):
        omniloc.estimate(odometry=odometry, sensors="odometry,sonar")
    with pytest.raises(ValueError, match="no 'tracker' in the inputs"):
        omniloc.estimate(odometry=odometry, sensors=["odometry", "tracker"])
    with pytest.raises(ValueError, match="odometry is required"):
        omniloc.estimate(odometry=odometry, gyro=arrays["gyro"], sensors=["gyro"])
    with pytest.raises(ValueError, match="tracker_rate must be > 0"):
        omniloc.estimate(odometry=odometry, tracker=arrays["tracker"], tracker_rate=0)
    with pytest.raises(ValueError, match="lsq"):
        omniloc.estimate(odometry=odometry, kinematics="magic")
    with pytest.raises(omniloc.ConfigError, match="key 'odometry.variance_bsis'") as caught:
        omniloc.estimate(odometry=odometry, config={"odometry": {"variance_bsis": 1e-4}})
    assert isinstance(caught.value, ValueError)
    with pytest.raises(ValueError, match="initial_pose: expected"):
        omniloc.estimate(odometry=odometry, initial_pose=(1.0, 2.0))
    with pytest.raises(ValueError, match="platform"):
        omniloc.estimate(odometry=odometry, platform="hexapod")
    with pytest.raises(omniloc.InputError, match="no-such-config.yaml"):
        omniloc.estimate(odometry=odometry, config="no-such-config.yaml")
    with pytest.raises(TypeError, match="config"):
        omniloc.estimate(odometry=odometry, config=42)


def test_simulator_errors():
    with pytest.raises(ValueError, match="seed must be an integer in"):
        omniloc.simulate(seed=-5)
    with pytest.raises(TypeError, match="seed must be an integer"):
        omniloc.simulate(seed=1.5)
    with pytest.raises(ValueError, match="hexagon"):
        omniloc.simulate("hexagon")
    with pytest.raises(ValueError, match="direction must be ccw or cw"):
        omniloc.simulate(direction="up")
    with pytest.raises(ValueError, match="waypoints"):
        omniloc.simulate("waypoints")
    with pytest.raises(ValueError, match="the simulator has the thesis's sensors only"):
        omniloc.simulate(sensors="odometry,twist")
    with pytest.raises(ValueError, match="bogus"):
        omniloc.simulate(set={"odometry.bogus": 1})


def test_read_run_errors(tmp_path, fused_run):
    with pytest.raises(omniloc.InputError, match="run.yaml"):
        omniloc.read_run(tmp_path / "nowhere")
    run = tmp_path / "bad"
    run.mkdir()
    shutil.copy(fused_run / "run.yaml", run / "run.yaml")
    (run / "gyro.csv").write_text("t,rate\n0,0.1\n0.008,abc\n")
    with pytest.raises(omniloc.InputError, match=r"gyro.csv:3:2"):
        omniloc.read_run(run)
