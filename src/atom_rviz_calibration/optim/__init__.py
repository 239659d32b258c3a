"""The optimiser: problem building, residuals with analytic Jacobians, LM with Schur
elimination, covariance, results and export. Pure Python; never imports rospy.

Typical use::

    problem = build_problem(dataset, load_data, Options(...))
    state0 = initial_state(problem)
    result = solve(problem, state0, progress=print)
"""
from .errors import CalibrationError, UnobservableError  # noqa: F401
from .initial import initial_atomic, initial_state  # noqa: F401
from .problem import DEFAULT_SIGMA, Options, Problem, build_problem  # noqa: F401
from .residuals import State, evaluate  # noqa: F401
from .solver import SolveResult, solve  # noqa: F401
