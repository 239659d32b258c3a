"""The optimiser: problem building, residuals with analytic Jacobians, LM with Schur elimination,
covariance, export, the results / report, and the evaluation of a calibrated dataset.
Pure Python (numpy, scipy, OpenCV); never imports rospy.

Typical use::

    problem = build_problem(dataset, load_data, Options(...))
    state0 = initial_state(problem)
    result = solve(problem, state0, progress=print)      # one least-squares solve
    outcome = calibrate(problem, state0, progress=print)  # solve, reject gross detections, estimate the noise

``optim.baseline`` holds the reference solvers the benchmarks compare against (scipy).
"""
from ..errors import CalibrationError, UnobservableError
from .uncertainty import covariance, transform_sigmas
from .evaluation import camera_to_camera, evaluate_calibration, lidar_to_camera, sensor_pose, truth_errors
from .export import load_truth, load_truth_params, optimised_dataset, write_dataset, write_urdf
from .initial import initial_atomic, initial_state
from .normal import LOSSES
from .problem import DEFAULT_SIGMA, DEPTH_NOISE, LIDAR_RESIDUALS, UNITS, Options, Problem, build_problem
from .report import (ACCURACY_BARS, EXIT_CODES, RMS_NOTE, collection_table, failure_dict, params_table, per_collection,
                     results_dict, results_table, sensor_table, table, verdict_lines, write_report)
from .residuals import State, evaluate
from .rounds import Outcome, calibrate
from .solver import SolveResult, solve

__all__ = ["CalibrationError", "UnobservableError", "covariance", "transform_sigmas", "camera_to_camera",
           "evaluate_calibration", "lidar_to_camera", "sensor_pose", "truth_errors", "load_truth", "load_truth_params",
           "optimised_dataset", "write_dataset", "write_urdf", "initial_atomic", "initial_state", "LOSSES",
           "DEFAULT_SIGMA", "DEPTH_NOISE", "LIDAR_RESIDUALS", "UNITS", "Options", "Problem", "build_problem", "ACCURACY_BARS",
           "EXIT_CODES", "RMS_NOTE", "collection_table", "failure_dict", "per_collection", "results_dict",
           "results_table", "params_table", "sensor_table", "table", "verdict_lines", "write_report", "State", "evaluate", "Outcome",
           "calibrate", "SolveResult", "solve"]
