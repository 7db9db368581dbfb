"""omniloc.estimate on numpy arrays gives the CLI's estimate file, column for column."""

import numpy as np
import pytest

import omniloc
from conftest import cli_estimate, load_csv, max_difference, run_cli

TOLERANCE = 1e-12  # issue 16; the two paths run the same code, so the difference is 0


def test_batch_from_numpy_arrays_matches_the_cli(fused_run, tmp_path):
    cli = cli_estimate(fused_run, tmp_path / "estimate.csv")
    result = omniloc.estimate(
        odometry=load_csv(fused_run / "odometry.csv"),
        gyro=load_csv(fused_run / "gyro.csv"),
        tracker=load_csv(fused_run / "tracker.csv"),
        platform="thesis",
        initial_pose=(2.5, 0.75, 0.0),  # run.yaml's
        tracker_calibration=fused_run / "tracker_calibration.yaml",
    )
    assert result["t"].shape == (len(cli),)
    assert result["pose"].shape == (len(cli), 3)
    assert result["covariance"].shape == (len(cli), 3, 3)
    columns = omniloc.estimate_columns(result)
    names = "t,x,y,psi,cov_xx,cov_xy,cov_xpsi,cov_yy,cov_ypsi,cov_psipsi".split(",")
    differences = {n: max_difference(columns[:, k], cli[:, k]) for k, n in enumerate(names)}
    print("max |binding - CLI| per column:", differences)
    assert max(differences.values()) <= TOLERANCE, differences
    assert np.allclose(result["covariance"], np.transpose(result["covariance"], (0, 2, 1)),
                       rtol=0, atol=0)
    assert result["sensors"] == ["odometry", "gyro", "tracker"]
    assert result["kinematics"] == "averaging"
    c = result["counters"]
    assert c["odometry"]["accepted"] == len(load_csv(fused_run / "odometry.csv"))
    assert c["tracker"]["applied"] + c["tracker"]["gated"] == len(load_csv(fused_run / "tracker.csv"))
    assert c["drift_measured"]


def test_batch_from_read_run_matches_the_cli(fused_run, tmp_path):
    cli = cli_estimate(fused_run, tmp_path / "estimate.csv")
    run = omniloc.read_run(fused_run)
    assert max_difference(omniloc.estimate_columns(omniloc.estimate(run)), cli) <= TOLERANCE
    # A path works as the run, too.
    assert max_difference(omniloc.estimate_columns(omniloc.estimate(str(fused_run))), cli) == 0


CONFIG = {"odometry": {"variance_basis": 2.0e-4}, "initial_covariance": [1e-4, 1e-4, 3e-4],
          "tracker": {"systematic_std": 0.01, "residual_correlated": False},
          "gyro": {"max_wait": 0.02}}


@pytest.mark.parametrize("cli_options,kwargs", [
    (["--sensors", "odometry"], {"sensors": ["odometry"]}),
    (["--sensors", "odometry,gyro", "--kinematics", "lsq"],
     {"sensors": "odometry,gyro", "kinematics": "lsq"}),
    (["--no-delay-compensation", "--tracker-rate", "5"],
     {"delay_compensation": False, "tracker_rate": 5}),
    (["--initial-pose", "2.4,0.8,0.05"], {"initial_pose": np.array([2.4, 0.8, 0.05])}),
    (["--config", "CONFIG"], {"config": CONFIG}),
    (["--config", "CONFIG"], {"config": "CONFIG"}),
], ids=["odometry-only", "gyro-lsq", "no-delay-rate", "initial-pose", "config-dict",
        "config-file"])
def test_options_match_the_cli(fused_run, tmp_path, cli_options, kwargs):
    config_file = tmp_path / "config.yaml"
    config_file.write_text(
        "odometry:\n  variance_basis: 2.0e-4\ninitial_covariance: [1.0e-4, 1.0e-4, 3.0e-4]\n"
        "tracker:\n  systematic_std: 0.01\n  residual_correlated: false\ngyro:\n  max_wait: 0.02\n")
    cli_options = [str(config_file) if o == "CONFIG" else o for o in cli_options]
    kwargs = {k: (config_file if isinstance(v, str) and v == "CONFIG" else v)
              for k, v in kwargs.items()}
    cli = cli_estimate(fused_run, tmp_path / "estimate.csv", *cli_options)
    result = omniloc.estimate(omniloc.read_run(fused_run), **kwargs)
    assert max_difference(omniloc.estimate_columns(result), cli) <= TOLERANCE


def test_config_files_merge_in_order_as_the_cli(fused_run, tmp_path):
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text("odometry:\n  variance_basis: 3.0e-4\nkinematics: lsq\n")
    second.write_text("odometry:\n  variance_basis: 1.0e-4\n")
    cli = cli_estimate(fused_run, tmp_path / "e.csv", "--config", first, "--config", second)
    result = omniloc.estimate(omniloc.read_run(fused_run), config=[first, {"odometry": {"variance_basis": 1.0e-4}}])
    assert result["kinematics"] == "lsq"
    assert max_difference(omniloc.estimate_columns(result), cli) <= TOLERANCE


def test_odometry_only_awc_run(odometry_run, tmp_path):
    cli = cli_estimate(odometry_run, tmp_path / "estimate.csv")
    result = omniloc.estimate(odometry=load_csv(odometry_run / "odometry.csv"),
                              initial_pose=omniloc.read_run(odometry_run)["initial_pose"])
    assert max_difference(omniloc.estimate_columns(result), cli) <= TOLERANCE


def test_stereo_run_matches_the_cli(stereo_run, tmp_path):
    run = omniloc.read_run(stereo_run)
    for landmarks in (None, "map"):
        options = [] if landmarks is None else ["--landmarks", landmarks]
        cli = cli_estimate(stereo_run, tmp_path / "estimate.csv", *options)
        result = omniloc.estimate(
            odometry=run["odometry"], gyro=run["gyro"], stereo=run["stereo"],
            landmarks=run["landmarks"], stereo_camera=run["stereo_camera"],
            initial_pose=run["initial_pose"], landmark_filter=landmarks)
        assert result["sensors"] == ["odometry", "gyro", "stereo"]
        assert result["counters"]["stereo"]["applied"] > 0
        assert max_difference(omniloc.estimate_columns(result), cli) <= TOLERANCE


def test_stereo_with_a_tracker_takes_the_map_filter_as_the_cli(tmp_path):
    # The augmented filter takes no other sensor: with a tracker and no filter chosen (nor
    # configured) both take the map filter, as configuration.md says.
    run_dir = tmp_path / "run"
    run_cli("simulate", "--scenario", "stereo-demo", "--sensors", "odometry,gyro,tracker,stereo",
            "--seed", "2", "--out", run_dir)
    cli = cli_estimate(run_dir, tmp_path / "estimate.csv")
    result = omniloc.estimate(omniloc.read_run(run_dir))
    assert sorted(result["sensors"]) == ["gyro", "odometry", "stereo", "tracker"]
    assert result["counters"]["stereo"]["entered"] == 0  # no landmark in an augmented state
    assert max_difference(omniloc.estimate_columns(result), cli) <= TOLERANCE


def test_twist_and_landmarks_run_matches_the_cli(twist_run, tmp_path):
    cli = cli_estimate(twist_run, tmp_path / "estimate.csv")
    run = omniloc.read_run(twist_run)
    assert run["source"] == "twist" and run["initial_pose"] is None
    result = omniloc.estimate(
        twist=load_csv(twist_run / "twist.csv"),
        landmark_obs=load_csv(twist_run / "landmark_obs.csv"),
        landmarks=load_csv(twist_run / "landmarks.csv"),
        landmark_sensor={"mount": [0.1, 0.0, 0.0], "range_std": 0.02, "bearing_std": 0.005})
    assert result["counters"]["landmarks"]["initialisation"] > 0  # the pose came from them
    assert max_difference(omniloc.estimate_columns(result), cli) <= TOLERANCE
    # With a pose given, as --initial-pose.
    cli = cli_estimate(twist_run, tmp_path / "estimate.csv", "--initial-pose", "2.5,0.75,0")
    result = omniloc.estimate(run, initial_pose=[2.5, 0.75, 0.0])
    assert max_difference(omniloc.estimate_columns(result), cli) <= TOLERANCE


def test_simulated_in_memory_estimates_as_the_written_run(fused_run, tmp_path):
    # The same run simulated by the binding, never written: its arrays and tables in memory
    # give the CLI's estimate of the directory the CLI wrote.
    cli = cli_estimate(fused_run, tmp_path / "estimate.csv")
    run = omniloc.simulate("circle", radius=1.75, sensors=["odometry", "gyro", "tracker"], seed=3)
    assert run["dir"] is None
    assert max_difference(omniloc.estimate_columns(omniloc.estimate(run)), cli) <= TOLERANCE
