"""Levenberg-Marquardt on the manifold of rigid transforms, Schur-eliminating the pattern poses.

Every iteration evaluates residuals + analytic Jacobians once, builds the reduced normal
equations (``n_global`` wide) and tries damped steps until the (robust) cost decreases. The best
iterate is always the current one, so a stop request returns it. Pure numpy; never imports rospy.
"""
import time
from dataclasses import dataclass, field

import numpy as np

from . import normal
from .uncertainty import check_observability
from ..errors import CalibrationError
from .residuals import apply_step, evaluate, reweight, sum_sq

STALL = 1e-3  # relative cost decrease below which a robust loss's steps switch to the second-order model


@dataclass
class SolveResult:
    """Outcome of :func:`solve`.

    Attributes
    ----------
    state : State            the best estimate
    status : str             "converged" | "stopped" | "failed" (max iterations -> "converged"
                             with a message saying so is not used: it is "failed")
    message : str
    iterations : int
    elapsed : float          seconds
    history : list of dict   one progress record per iteration
    warnings : list of str
    blocks : list            residual blocks with Jacobians at ``state``
    """
    state: object
    status: str
    message: str
    iterations: int
    elapsed: float
    history: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    blocks: list = None      # residual blocks with Jacobians at ``state`` (the sigmas of the solve)


def vd_label(problem, v):
    """``007`` (``007 board_2`` with several patterns): a view, for messages."""
    lab = problem.view_label(v)
    return lab["collection"] + (f" {lab['pattern']}" if "pattern" in lab else "")


def sensor_rms(problem, blocks):
    """{sensor: RMS residual in the sensor's units (px or m)}."""
    sigma = {s.name: s.sigma for s in problem.sensors}
    return {name: float(np.sqrt(v / n)) * sigma[name] if n else float("nan") for name, (v, n) in sum_sq(blocks).items()}


def _record(problem, it, blocks, t0, status, message=""):
    return {"iteration": it, "total_error": float(sum(v for v, _ in sum_sq(blocks).values())),
            "sensor_rms": sensor_rms(problem, blocks), "units": {s.name: s.units for s in problem.sensors},
            "elapsed": time.monotonic() - t0, "status": status, "message": message}


def solve(problem, state, progress=None, should_stop=None, check_gauge=True, final=True, it0=0, t0=None, phase="",
          warm=False, between=None):
    """Minimise the (robust) sum of squared normalised residuals from ``state``.

    With range residuals for the LiDAR board points (the default, per point) and the linear loss,
    the solve runs in two phases: first with point-to-plane residuals summed by moments (cheap
    iterations), then with the range residuals from there (one or two iterations). With ``warm``
    (``state`` is already close: a re-solve after the weights or the data changed) only the second.
    ``between(first)`` is called with the first phase's :class:`SolveResult` before the second
    starts (it may change the sensors' sigmas). See :func:`solve_once` for the other parameters.
    """
    opt = problem.options
    lidars = any(not s.is_camera for s in problem.sensors)
    t0 = time.monotonic() if t0 is None else t0
    if not (opt.lidar_residual == "range" and opt.loss == "linear" and lidars):
        return solve_once(problem, state, progress, should_stop, check_gauge, final, it0, t0, phase)
    pre = f"{phase}; " if phase else ""
    first = None
    if not warm:
        opt.lidar_residual, ftol = "plane", opt.ftol
        opt.ftol = max(ftol, 1e-6)  # phase 1 only has to get close: phase 2 finishes the job
        try:
            first = solve_once(problem, state, progress, should_stop, check_gauge, final=False, it0=it0, t0=t0,
                               phase=pre + "phase 1/2: LiDAR point-to-plane")
        finally:
            opt.lidar_residual, opt.ftol = "range", ftol
        if first.status != "converged":
            return first
        if between:
            between(first)
        state, it0, check_gauge = first.state, first.iterations, False
    # From the plane optimum (about a sigma away, on a nearly linear problem) one Gauss-Newton step
    # reaches the range optimum to a small fraction of a sigma: stop after an accepted step that
    # lowers the cost by less than 1e-4 (relative).
    ftol = opt.ftol
    opt.ftol = max(ftol, 1e-4)
    try:
        second = solve_once(problem, state, progress, should_stop, check_gauge, final, it0=it0, t0=t0,
                            phase=pre + "phase 2/2: LiDAR range along the beam")
    finally:
        opt.ftol = ftol
    if first is not None:
        second.history = first.history + second.history[1:]
        second.warnings = first.warnings
    second.elapsed = time.monotonic() - t0
    return second


def solve_once(problem, state, progress=None, should_stop=None, check_gauge=True, final=True, it0=0, t0=None,
               phase=""):
    """One Levenberg-Marquardt run with the problem's residuals as configured.

    Parameters
    ----------
    problem : Problem
    state : State            the initial estimate (not modified)
    progress : callable(dict) or None
        Called at iteration 0 and after every accepted step with ``iteration, total_error,
        sensor_rms {name: value}, units {name: "px"|"m"}, elapsed, status, message``.
    should_stop : callable() -> bool, or None
        Polled between steps; when it returns True the best iterate so far is returned, "stopped".
    check_gauge : bool
        Raise :class:`UnobservableError` if the problem is not fully constrained at the start.
    final : bool
        False for a first phase: its last record says "running", not "converged".
    it0, t0 : int, float
        Iteration offset and start time (a second phase continues the first one's numbering).
    phase : str
        Names the phase in the records' messages. The residual model changes between phases, so
        the cost does too: a second phase reports its starting record at the same iteration, so
        a plot shows the switch as a step at one iteration rather than as a cost that rose.

    The LiDAR sensors' range weights (``problem.sensors[i].w``) are left at the returned state.

    Raises
    ------
    UnobservableError, CalibrationError
    """
    opt = problem.options
    loss, k = opt.loss, float(opt.f_scale)
    lay = problem.layout
    t0 = time.monotonic() if t0 is None else t0
    reweight(problem, state)  # LiDAR range weights at the start point (frozen within an iteration)
    blocks = evaluate(problem, state, jac=True)
    for name, (v, _) in sum_sq(blocks).items():
        if not np.isfinite(v):
            raise CalibrationError(f"sensor '{name}': initial residuals are not finite "
                                   "(points behind a camera or a degenerate initial pose?)")
    f = normal.cost(blocks, loss, k)
    history = [_record(problem, it0, blocks, t0, "starting" if it0 == 0 else "running", phase)]
    if progress:
        progress(dict(history[-1], state=state))  # the current estimate for live views (not kept in history)
    second = False  # robust losses: IRLS rows until the decrease stalls, then the second-order model
    ne = normal.build(blocks, lay.n_global, lay.n_local, loss, k)
    warnings = []
    if check_gauge:
        check_observability(problem, ne)
    if lay.n_local:
        rank = normal.reduced(ne, 0.0)[3]
        weak = [vd_label(problem, v) for v in np.flatnonzero((rank < 6) & lay.local_views)]
        if weak:  # harmless for the sensors (marginalised exactly), but say so
            warnings.append(f"pattern pose not fully observed in collections {', '.join(weak[:10])}"
                            f"{' ...' if len(weak) > 10 else ''} (e.g. seen by a 2D LiDAR only)")
    lam, status, message, it = 1e-4, None, "", it0
    while status is None:
        if should_stop and should_stop():
            status, message = "stopped", f"stopped by request after {it} iterations"
            break
        if it - it0 >= opt.max_iterations:
            status, message = "failed", f"did not converge in {opt.max_iterations} iterations"
            break
        accepted = False
        for _ in range(30):
            dg, dl = normal.solve_step(ne, lam)
            trial = apply_step(problem, state, dg, dl)
            tblocks = evaluate(problem, trial, jac=False)
            ft = normal.cost(tblocks, loss, k)
            if np.isfinite(ft) and ft < f:
                accepted = True
                break
            lam *= 10.0
        step = max(np.max(np.abs(dg), initial=0.0), np.max(np.abs(dl), initial=0.0) if dl is not None else 0.0)
        if not accepted:
            status = "converged"
            message = f"converged: no step decreases the cost (after {it} iterations)"
            break
        it += 1
        decrease = (f - ft) / max(f, 1e-300)
        state = trial
        lam = max(lam / 10.0, 1e-9)
        reweight(problem, state)
        blocks = evaluate(problem, state, jac=True)
        f = normal.cost(blocks, loss, k)
        if decrease < opt.ftol or step < opt.xtol:
            status = "converged"
            message = (f"converged after {it} iterations (relative cost decrease {decrease:.1e}, "
                       f"largest step {step:.1e})")
        shown = "running" if status is None or not final else status
        history.append(_record(problem, it, blocks, t0, shown, f"{phase}: {message}" if phase and message else message or phase))
        if progress:
            progress(dict(history[-1], state=state))
        if status is None:
            second = second or (loss != "linear" and decrease < STALL)
            ne = normal.build(blocks, lay.n_global, lay.n_local, loss, k, second)
    return SolveResult(state, status, message, it, time.monotonic() - t0, history, warnings, blocks)
