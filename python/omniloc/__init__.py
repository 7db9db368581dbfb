"""omniloc from Python: the pose estimator, the simulator, the run-directory reader and the
evaluation metrics of the C++ library, on numpy arrays (docs/python.md).

A *run* is a dict, as ``simulate`` and ``read_run`` give it::

    run["odometry"]      (N, 1 + 2M)  t, drive_1, steer_1, ..., drive_M, steer_M   [s, rad]
    run["twist"]         (N, 4)       t, vx, vy, omega        (robots that log v and omega)
    run["gyro"]          (K, 2)       t, rate                 [s, rad/s]
    run["tracker"]       (L, 3)       t, x, y                 [s, m]  (t: arrival time)
    run["landmark_obs"]  (Q, 4)       t, id, range, bearing   [s, -, m, rad]
    run["landmarks"]     (P, 3)       id, x, y                the map, world frame [m]
    run["stereo"]        (S, 7)       t, frame, landmark_id, u_left, v_left, u_right, v_right
    run["stereo_truth"]  (S, 7)       the simulator's ideal stereo readings
    run["groundtruth"]   (G, 4)       t, x, y, psi            [s, m, m, rad]
    run["tracker_calibration"]        the tracker's table (tracker_calibration.yaml) as a dict
    run["platform"], run["initial_pose"] (3,), run["sensors"], run["source"] ("wheels"|"twist"),
    run["twist_parameters"], run["landmark_sensor"], run["stereo_camera"] (run.yaml's sections),
    run["info"] (run.yaml as a dict), run["dir"]

with None for what the run does not have. The columns are those of the run directory's files
(docs/run-format.md), so ``numpy.loadtxt(path, delimiter=",", skiprows=1)`` of a file gives
the same array.
"""

from os import PathLike as _PathLike

from . import _omniloc
from ._omniloc import ConfigError, Estimator, InputError

__version__ = _omniloc.__version__

__all__ = [
    "ConfigError",
    "Estimator",
    "InputError",
    "estimate",
    "estimate_columns",
    "evaluate",
    "read_estimate",
    "read_run",
    "simulate",
    "write_estimate",
]

# The sensors the estimator takes (run.yaml may also list "images", which it does not).
_ESTIMATOR_SENSORS = ("odometry", "twist", "gyro", "tracker", "landmarks", "stereo")


def simulate(scenario="circle", *, length=None, radius=None, turns=None, speed=None,
             direction="ccw", waypoints=None, standstill=None, duration=None, wheels="iwc",
             sensors="odometry", noise="default", seed=1, config=None, set=None, out=None):
    """Simulates a scenario, as ``omniloc simulate`` does, and returns the run (a dict).

    scenario: straight | circle | figure8 | waypoints | standstill | grid-survey | stereo-demo.
    length [m] (straight), radius [m], turns (circle), speed [m/s], direction ccw | cw,
    waypoints (K, 2) [m] (scenario "waypoints"), standstill [s] before the motion (20 s by
    default with a gyro), duration [s] (scenario "standstill"), wheels iwc | awc,
    sensors "odometry,gyro,tracker,stereo,images" (str or list), noise default | random | none,
    seed >= 0. config: the true simulator parameters (a dict in the --config file's layout, a
    YAML file's path, or a list of them); set: --set overrides, a dict
    {"odometry.variance_basis": 2e-4} or a list of "PATH=VALUE" strings.
    out: also write the run directory there (with rendered images when sensors has "images").
    """
    return _omniloc._simulate(
        scenario=scenario, length=length, radius=radius, turns=turns, speed=speed,
        direction=direction, waypoints=waypoints, standstill=standstill, duration=duration,
        wheels=wheels, sensors=sensors, noise=noise, seed=seed, config=config, set=set,
        out=None if out is None else str(out) if isinstance(out, _PathLike) else out)


def read_run(run_dir):
    """Reads a run directory (run.yaml and the files it has) into a run dict of arrays.

    Files are read with the CLI's readers and rules: a malformed file raises InputError (a
    ValueError) naming the file, line and column; non-finite values in well-formed rows are
    kept, for the estimator to reject and count.
    """
    return _omniloc._read_run(run_dir)


def estimate(run=None, *, odometry=None, gyro=None, tracker=None, twist=None, landmark_obs=None,
             landmarks=None, stereo=None, platform=None, config=None, initial_pose=None,
             sensors=None, kinematics=None, tracker_calibration=None, tracker_rate=None,
             delay_compensation=True, landmark_filter=None, twist_parameters=None,
             landmark_sensor=None, stereo_camera=None, strict=False):
    """Estimates a whole run in batch, as ``omniloc estimate`` does, and returns a dict:

        t (N,), pose (N, 3) x, y, psi, covariance (N, 3, 3) over (x, y, psi): the initial pose,
        then one row per odometry step (the causal estimate, as the CLI's estimate file);
        counters (a dict per sensor), kinematics, sensors (those used).

    run: a run dict (simulate, read_run) or a run directory's path; its arrays and run.yaml
    sections are the inputs, and any keyword given replaces that input. Without a run, give the
    arrays: odometry (N, 1 + 2M) or twist (N, 4), and any of gyro, tracker, landmark_obs with
    landmarks (the map), stereo with landmarks.

    platform: None (the thesis's platform), a preset name ("thesis") or a dict in run.yaml's
    `platform:` layout. config: estimator settings as `--config` takes them (a dict in that
    YAML layout, a file's path, or a list merged in order). initial_pose (x, y, psi): as
    --initial-pose (over the config's, over the run's); with none anywhere, landmarks or stereo
    give it, else the origin. sensors: the sensors to use (default: every one the inputs
    have). kinematics lsq | averaging, tracker_rate [Hz], delay_compensation,
    landmark_filter map | augmented: as the CLI's options. tracker_calibration: the tracker's
    table (a dict as read_run gives it, or a tracker_calibration.yaml path); without one,
    tracker fixes are used raw. twist_parameters, landmark_sensor, stereo_camera: run.yaml's
    `twist:`, `landmark_sensor:` and `stereo:` sections (dicts). strict: a non-finite value is
    a ValueError (the CLI's --strict) instead of a rejected, counted sample.

    Bad arrays raise ValueError (wrong shape, time going back in odometry or twist, ...).
    """
    inputs = dict(odometry=odometry, gyro=gyro, tracker=tracker, twist=twist,
                  landmark_obs=landmark_obs, landmarks=landmarks, stereo=stereo,
                  platform=platform, tracker_calibration=tracker_calibration,
                  twist_parameters=twist_parameters, landmark_sensor=landmark_sensor,
                  stereo_camera=stereo_camera)
    run_initial_pose = None
    if run is not None:
        if isinstance(run, (str, _PathLike)):
            run = read_run(run)
        for key, value in inputs.items():
            if value is None:
                inputs[key] = run.get(key)
        run_initial_pose = run.get("initial_pose")
        if sensors is None and run.get("sensors") is not None:
            # The CLI's default: every sensor run.yaml lists.
            sensors = [s for s in run["sensors"] if s in _ESTIMATOR_SENSORS]
    return _omniloc._estimate(
        **inputs, config=config, run_initial_pose=run_initial_pose, initial_pose=initial_pose,
        sensors=sensors, kinematics=kinematics, tracker_rate=tracker_rate,
        delay_compensation=delay_compensation, landmark_filter=landmark_filter, strict=strict)


def estimate_columns(result):
    """An estimate (estimate(), read_estimate()) as an (N, 10) array in the estimate file's
    columns: t, x, y, psi, cov_xx, cov_xy, cov_xpsi, cov_yy, cov_ypsi, cov_psipsi."""
    import numpy as np

    p = np.asarray(result["covariance"])
    return np.column_stack([result["t"], result["pose"], p[:, 0, 0], p[:, 0, 1], p[:, 0, 2],
                            p[:, 1, 1], p[:, 1, 2], p[:, 2, 2]])


def read_estimate(path):
    """An estimate file (omniloc's CSV) as a dict t, pose, covariance."""
    return _omniloc._read_estimate(path)


def write_estimate(path, result, format="csv"):
    """Writes an estimate (a dict t, pose, covariance) as omniloc's CSV or a TUM file."""
    _omniloc._write_estimate(path, result["t"], result["pose"], result.get("covariance"), format)


def evaluate(truth, estimate, *, max_truth_gap=None):
    """The metrics of ``omniloc evaluate --json`` (evaluateTrajectory), as a dict:

        e_long, e_lat [m], e_psi [rad]: true minus estimate at the end pose, platform frame;
        rmse_position [m], rmse_heading [rad], nees_mean, rows_matched, rows_unmatched,
        nees_rows.

    truth: a (G, 4) array t, x, y, psi, a run dict (its groundtruth) or a run directory.
    estimate: a dict t, pose[, covariance] (estimate(), read_estimate()), an (N, 10) array in
    the estimate file's columns, or an estimate file's path. Rows outside the truth's span or
    across its gaps (longer than max_truth_gap [s], by default ten median intervals) are
    counted, not scored; no row within the span is a ValueError.
    """
    import numpy as np

    if isinstance(truth, (str, _PathLike)):
        truth = read_run(truth)
    if isinstance(truth, dict):
        if truth.get("groundtruth") is None:
            raise ValueError("truth: the run has no ground truth (groundtruth.csv)")
        truth = truth["groundtruth"]
    if isinstance(estimate, (str, _PathLike)):
        estimate = read_estimate(estimate)
    if isinstance(estimate, dict):
        t, pose, covariance = estimate["t"], estimate["pose"], estimate.get("covariance")
    else:
        e = np.asarray(estimate, dtype=float)
        if e.ndim != 2 or e.shape[1] != 10:
            raise ValueError("estimate: expected a dict t, pose, covariance or an (N, 10) array "
                             "in the estimate file's columns, got shape %s" % (e.shape,))
        t, pose = e[:, 0], e[:, 1:4]
        covariance = np.empty((len(e), 3, 3))
        for k, (r, c) in enumerate([(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]):
            covariance[:, r, c] = covariance[:, c, r] = e[:, 4 + k]
    return _omniloc._evaluate(truth=truth, t=t, pose=pose, covariance=covariance,
                              max_truth_gap=max_truth_gap)
