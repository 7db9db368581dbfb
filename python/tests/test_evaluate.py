"""omniloc.evaluate gives `omniloc evaluate --json`'s metrics."""

import numpy as np
import pytest

import omniloc
from conftest import cli_estimate, cli_evaluate, load_csv

KEYS = ("e_long", "e_lat", "e_psi", "rmse_position", "rmse_heading", "nees_mean")
COUNTS = ("rows_matched", "rows_unmatched", "nees_rows")


def assert_metrics_equal(mine, cli):
    for key in KEYS:
        assert abs(mine[key] - cli[key]) <= 1e-12 * max(1.0, abs(cli[key])), (key, mine[key], cli[key])
    for key in COUNTS:
        if key in cli:
            assert mine[key] == cli[key], key


@pytest.mark.parametrize("sensors", ["odometry", "odometry,gyro", "odometry,gyro,tracker"])
def test_metrics_equal_the_cli(fused_run, tmp_path, sensors):
    cli_estimate(fused_run, tmp_path / "estimate.csv", "--sensors", sensors)
    cli = cli_evaluate(fused_run, tmp_path / "estimate.csv")
    run = omniloc.read_run(fused_run)
    result = omniloc.estimate(run, sensors=sensors)
    assert_metrics_equal(omniloc.evaluate(run, result), cli)                     # dicts
    assert_metrics_equal(omniloc.evaluate(run["groundtruth"], result), cli)      # truth array
    assert_metrics_equal(omniloc.evaluate(fused_run, tmp_path / "estimate.csv"), cli)  # paths
    table = load_csv(tmp_path / "estimate.csv")
    assert_metrics_equal(omniloc.evaluate(load_csv(fused_run / "groundtruth.csv"), table), cli)


def test_metrics_of_a_stereo_run(stereo_run, tmp_path):
    cli_estimate(stereo_run, tmp_path / "estimate.csv")
    cli = cli_evaluate(stereo_run, tmp_path / "estimate.csv")
    run = omniloc.read_run(stereo_run)
    assert_metrics_equal(omniloc.evaluate(run, omniloc.estimate(run)), cli)


def test_without_covariance_no_nees(fused_run):
    run = omniloc.read_run(fused_run)
    result = omniloc.estimate(run, sensors="odometry")
    m = omniloc.evaluate(run, {"t": result["t"], "pose": result["pose"]})
    assert m["nees_rows"] == 0
    assert m["rmse_position"] == omniloc.evaluate(run, result)["rmse_position"]


def test_rows_outside_the_truth_are_counted_not_scored(fused_run):
    run = omniloc.read_run(fused_run)
    result = omniloc.estimate(run, sensors="odometry")
    late = dict(result, t=result["t"] + 1000.0)
    with pytest.raises(ValueError, match="within"):
        omniloc.evaluate(run, late)
    half = len(result["t"]) // 2
    shifted = dict(result, t=result["t"] + result["t"][half])
    m = omniloc.evaluate(run, shifted)
    assert m["rows_unmatched"] > 0 and m["rows_matched"] + m["rows_unmatched"] == len(result["t"])
    assert np.isfinite(m["rmse_position"])


def test_evaluate_argument_errors(fused_run):
    run = omniloc.read_run(fused_run)
    result = omniloc.estimate(run, sensors="odometry")
    with pytest.raises(ValueError, match=r"truth: expected an array of shape \(N, 4\)"):
        omniloc.evaluate(run["groundtruth"][:, :3], result)
    with pytest.raises(ValueError, match="estimate: expected a dict"):
        omniloc.evaluate(run, np.zeros((5, 4)))
    with pytest.raises(ValueError, match="does not increase"):
        omniloc.evaluate(run, dict(result, t=result["t"][::-1].copy()))
