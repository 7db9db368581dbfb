"""omniloc.Estimator fed sample by sample gives what the batch estimate gives."""

import numpy as np
import pytest

import omniloc
from conftest import max_difference

# At equal times the replay feeds the gyro, then odometry, then the absolute sensors
# (estimateRun); a user feeding live data sorts by arrival time the same way.
ORDER = {"gyro": 0, "odometry": 1, "twist": 2, "tracker": 3, "landmarks": 4, "stereo": 5}


def arrival_order(streams):
    """(kind, row) of every sample of every stream, by time, ties in ORDER, then file order."""
    events = []
    for kind, rows in streams.items():
        if kind == "stereo":  # one event per frame
            frames = np.unique(rows[:, 1])
            for frame in frames:
                block = rows[rows[:, 1] == frame]
                events.append((block[0, 0], ORDER[kind], len(events), kind, block))
            continue
        for k, row in enumerate(rows):
            events.append((row[0], ORDER[kind], k, kind, row))
    events.sort(key=lambda e: e[:3])
    return [(kind, row) for _, _, _, kind, row in events]


def replay(estimator, streams):
    """Feeds the samples in arrival order; returns the rows estimateRun writes: the first
    step's estimate, then every new step's as it is done (Estimator.recent_step)."""
    rows, emitted = [], 0
    m = estimator.module_count

    def emit():
        nonlocal emitted
        if not estimator.started():
            return
        steps = estimator.step_count()
        if not rows:
            rows.append(estimator.recent_step(steps))
        emitted = min(emitted, steps)
        rows.extend(estimator.recent_step(steps - k) for k in range(emitted + 1, steps + 1))
        emitted = steps

    for kind, row in arrival_order(streams):
        if kind == "odometry":
            estimator.add_odometry(row[0], row[1::2][:m], row[2::2][:m])
        elif kind == "gyro":
            estimator.add_gyro(*row)
        elif kind == "tracker":
            estimator.add_tracker(*row)
        elif kind == "twist":
            estimator.add_twist(*row)
        elif kind == "landmarks":
            estimator.add_landmark(*row)
        else:
            estimator.add_stereo_frame(row)
        emit()
    estimator.finish()
    emit()
    return {"t": np.array([r["t"] for r in rows]),
            "pose": np.array([r["pose"] for r in rows]),
            "covariance": np.array([r["covariance"] for r in rows])}


def assert_same(batch, sampled):
    for key in ("t", "pose", "covariance"):
        assert max_difference(batch[key], sampled[key]) == 0.0, key


def test_sample_by_sample_equals_batch_fused(fused_run):
    run = omniloc.read_run(fused_run)
    batch = omniloc.estimate(run)
    estimator = omniloc.Estimator(platform=run["platform"], initial_pose=run["initial_pose"],
                                  tracker_calibration=run["tracker_calibration"])
    assert estimator.sensors == ["odometry", "gyro", "tracker"]
    assert estimator.kinematics == batch["kinematics"]
    sampled = replay(estimator, {k: run[k] for k in ("odometry", "gyro", "tracker")})
    assert_same(batch, sampled)
    assert estimator.counters() == batch["counters"]
    assert max_difference(estimator.pose(), batch["pose"][-1]) == 0.0
    assert max_difference(estimator.covariance(), batch["covariance"][-1]) == 0.0
    assert estimator.time() == batch["t"][-1]
    past = estimator.estimate_at(batch["t"][-1] - 0.5)
    assert past is not None and past["pose"].shape == (3,)


def test_sample_by_sample_equals_batch_with_config_and_sensors(fused_run):
    run = omniloc.read_run(fused_run)
    options = dict(config={"odometry": {"variance_basis": 2e-4}}, kinematics="lsq",
                   sensors=["odometry", "gyro"])
    batch = omniloc.estimate(run, **options)
    estimator = omniloc.Estimator(platform=run["platform"], initial_pose=run["initial_pose"],
                                  **options)
    sampled = replay(estimator, {k: run[k] for k in ("odometry", "gyro")})
    assert_same(batch, sampled)
    assert estimator.counters() == batch["counters"]


def test_sample_by_sample_equals_batch_twist_landmarks(twist_run):
    run = omniloc.read_run(twist_run)
    batch = omniloc.estimate(run)
    estimator = omniloc.Estimator(source="twist", landmarks=run["landmarks"],
                                  landmark_sensor=run["landmark_sensor"])
    assert estimator.sensors == ["twist", "landmarks"]
    assert not estimator.initialised()
    sampled = replay(estimator, {"twist": run["twist"], "landmarks": run["landmark_obs"]})
    assert estimator.initialised()
    assert_same(batch, sampled)
    assert estimator.counters() == batch["counters"]


def test_sample_by_sample_equals_batch_stereo(stereo_run):
    run = omniloc.read_run(stereo_run)
    batch = omniloc.estimate(run)
    estimator = omniloc.Estimator(sensors="odometry,gyro,stereo", platform=run["platform"],
                                  initial_pose=run["initial_pose"], landmarks=run["landmarks"],
                                  stereo_camera=run["stereo_camera"])
    sampled = replay(estimator, {k: run[k] for k in ("odometry", "gyro", "stereo")})
    assert_same(batch, sampled)
    assert estimator.counters() == batch["counters"]


def test_outcomes_are_named():
    e = omniloc.Estimator(sensors=["odometry", "gyro"])
    zeros = np.zeros(4)
    assert e.add_odometry(0.0, zeros, zeros) == "initialised"
    assert e.add_odometry(0.008, zeros + 1e-3, zeros) == "propagated"
    assert e.add_odometry(0.004, zeros, zeros) == "rejected_time"
    assert e.add_odometry(0.016, [np.nan, 0, 0, 0], zeros) == "rejected_non_finite"
    assert e.add_gyro(0.0, np.inf) == "rejected_non_finite"
    assert e.add_tracker(0.1, 1.0, 2.0) == "ignored"  # the tracker is not among the sensors
    counters = e.counters()
    assert counters["odometry"] == {"accepted": 2, "rejected_non_finite": 1, "rejected_time": 1,
                                    "rejected_module_count": 0}
    assert counters["gyro"]["rejected_non_finite"] == 1
    assert counters["tracker"]["ignored"] == 1


def test_estimator_argument_errors():
    e = omniloc.Estimator()
    with pytest.raises(ValueError, match="drive: expected 4 values"):
        e.add_odometry(0.0, [0.0, 0.0], [0.0] * 4)
    with pytest.raises(ValueError, match="source must be 'wheels' or 'twist'"):
        omniloc.Estimator(source="legs")
    with pytest.raises(ValueError, match="no 'twist' in the inputs"):
        omniloc.Estimator(sensors=["odometry", "twist"])
    with pytest.raises(ValueError, match="landmarks: the map"):
        omniloc.Estimator(sensors=["odometry", "landmarks"])
    with pytest.raises(IndexError):
        e.recent_step(5)
