"""A whole calibration: solve, judge the residuals, reject gross detections, estimate every
sensor's noise, re-solve, until nothing changes; then the verdict.

1. Solve with the configured noise sigmas.
2. Judge (:mod:`.verdict`): every collection x sensor detection's normalised RMS against its
   sensor's robust noise (the typical detection's RMS). A least-squares solution spreads a gross
   detection's error over the others (the worse the detection, the more), so when one looks even
   half-way gross the judgement is made again at a robust (Huber) solution, where it stands out.
   With gross detections and rejection on, drop what :func:`.verdict.pick` chooses (ambiguous ones:
   the one whose removal leaves the lowest cost), re-solve, judge again.
3. With nothing (more) to drop and noise estimation on, set every sensor's sigmas to their
   variance-component estimates (the robust ones while gross detections are left, which would
   inflate the others); re-solve while a sigma changes by more than :data:`NOISE_TOL`.
4. Verdict: ``converged`` when no gross detection is left, else ``converged_with_outliers``;
   ``failed`` / ``stopped`` from the solver.
Pure numpy; never imports rospy.
"""
import time
from dataclasses import dataclass, field

from ..errors import UnobservableError
from . import noise, normal
from . import verdict as vd
from .initial import pattern_pose
from .moments import MomentBlock
from .residuals import evaluate
from .solver import solve
from .subset import detection_counts, sliced_state, without

NOISE_TOL = 0.05      # re-solve while an estimated sigma moves by more than this fraction
MAX_NOISE_ROUNDS = 8
MAX_REJECTION_ROUNDS = 10
CHECK_AT = 0.5        # a detection above this fraction of the threshold triggers the robust check
CHECK_LOSS = "huber"


@dataclass
class Outcome:
    """What :func:`calibrate` found.

    Attributes
    ----------
    problem : Problem            the final problem (rejected detections removed)
    result : SolveResult         the last solve, with the iterations, time, history and warnings of all
    verdict : str                one of :data:`.verdict.VERDICTS`
    status, message : str        the status text and one sentence for people
    rejected : list of dict      the dropped detections (:func:`.verdict.detections` fields + ``round``, ``reason``)
    gross : list of dict         gross detections left (figures from the judgement that found them)
    detections : list of dict    every detection at the final estimate, normalised by the robust sigma
    noise : dict                 {sensor: {"configured", "estimated", "robust", "redundancy", "limit",
                                 "limit_estimated", "limit_redundancy"}} (sensor units; limit: LiDAR / depth)
    counts : dict                {sensor: detections at the start}
    rounds : int                 re-solves done because of rejections
    """
    problem: object
    result: object
    verdict: str
    status: str
    message: str
    rejected: list = field(default_factory=list)
    gross: list = field(default_factory=list)
    detections: list = field(default_factory=list)
    noise: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    rounds: int = 0


class _Run:
    """What the rounds share: the problem, the accepted result, one iteration count and clock."""

    def __init__(self, problem, progress, should_stop):
        self.problem, self.progress, self.should_stop = problem, progress, should_stop
        self.t0 = time.monotonic()
        self.history, self.warnings, self.result, self.it = [], [], None, 0

    def solve(self, state, phase="", warm=False, check_gauge=True, problem=None, live=True, between=None):
        """A solve continuing the iteration count (its records go to the progress when ``live``)."""
        return solve(problem or self.problem, state, self.progress if live else None, self.should_stop, check_gauge,
                     final=False, it0=self.it, t0=self.t0, phase=phase, warm=warm, between=between)

    def commit(self, res, problem=None, replay=False):
        """Make ``res`` (of ``problem``) the current result; ``replay`` its records to the progress."""
        if replay and self.progress:
            for rec in res.history:
                self.progress(rec)
        self.history += res.history if not self.history else res.history[1:]
        self.warnings += [w for w in res.warnings if w not in self.warnings]
        self.result, self.it = res, res.iterations
        self.problem = problem or self.problem

    def note(self, res):
        """Count the iterations of a solve that is not kept (they were shown)."""
        self.history += res.history[1:]
        self.it = res.iterations


@dataclass
class _Judged:
    """The residuals' figures at one estimate (with the sigmas then in use)."""
    redundancy: dict
    robust: dict
    estimated: dict
    detections: list


def _judge(problem, state, jb=None):
    """:class:`_Judged` at ``state`` (``jb``: its residual blocks with Jacobians, if at hand)."""
    opt = problem.options
    jb = jb if jb is not None else evaluate(problem, state, jac=True)
    red = noise.redundancy(problem, jb, opt.loss, opt.f_scale)
    pb = jb if not any(isinstance(b, MomentBlock) for b in jb) else evaluate(problem, state, moments=False)
    robust = noise.robust_sigmas(problem, pb, red)
    est = noise.estimated_sigmas(problem, jb, red, opt.loss, opt.f_scale)
    return _Judged(red, robust, est, vd.detections(problem, pb, robust))


def _early_estimate(problem):
    """The hook between the first solve's phases: the cameras' and the limit points' noise from the
    point-to-plane optimum (their residuals are those of the second phase), so that the second phase
    already weights them right. The LiDAR board points' noise waits for their range residuals."""
    def hook(first):
        opt = problem.options
        est = noise.estimated_sigmas(problem, first.blocks, noise.redundancy(problem, first.blocks, opt.loss, opt.f_scale),
                                     opt.loss, opt.f_scale)
        _set_sigmas(problem, {s.name: est.get((s.name, "main")) for s in problem.sensors if s.is_camera},
                    {s.name: est.get((s.name, "limit")) for s in problem.sensors if not s.is_camera})
    return hook


def _sigmas(problem):
    return {s.name: (s.sigma, s.sigma_limit) for s in problem.sensors}


def _restore(problem, saved):
    for s in problem.sensors:
        s.sigma, s.sigma_limit = saved[s.name]


def _set_sigmas(problem, sigmas, limits=None):
    """Set the sensors' noise: ``sigmas`` {sensor: main sigma}, ``limits`` {sensor: limit sigma}
    (None values are left alone); the largest relative change."""
    change = 0.0
    for s in problem.sensors:
        for attr, new in (("sigma", (sigmas or {}).get(s.name)), ("sigma_limit", (limits or {}).get(s.name))):
            if new and getattr(s, attr):
                change = max(change, abs(new / getattr(s, attr) - 1.0))
                setattr(s, attr, new)
    return change


def _robust_check(run, judged):
    """Re-solve with the :data:`CHECK_LOSS` loss (weights from the robust sigmas) from the current
    estimate; ``(SolveResult, _Judged)`` there, or None. The current result is kept."""
    problem, opt = run.problem, run.problem.options
    saved, loss = _sigmas(problem), opt.loss
    _set_sigmas(problem, judged.robust)
    opt.loss = CHECK_LOSS
    try:
        res = run.solve(run.result.state, phase=f"outlier check ({CHECK_LOSS} loss)", warm=True, check_gauge=False)
        run.note(res)
        return (res, _judge(problem, res.state, res.blocks)) if res.status == "converged" else None
    finally:
        opt.loss = loss
        _restore(problem, saved)


def _try(run, state, drop, robust, live):
    """Solve the problem without ``drop`` from ``state``: (problem, SolveResult), or None if that
    leaves it unobservable."""
    problem = run.problem
    new, kept = without(problem, [(d["collection"], d.get("pattern"), d["sensor"]) for d in drop],
                        reason="every detection rejected as an outlier")
    if problem.options.estimate_noise:
        _set_sigmas(new, robust)
    state = sliced_state(state, kept)
    for d in drop:  # the per-view poses the dropped detections pulled: afresh from what is left
        try:
            v = new.view_index(d["collection"], d.get("pattern"))
        except (KeyError, ValueError):
            continue
        if new.patterns[int(new.view_pattern[v])].per_view:
            T = pattern_pose(new, state, v)
            if T is not None:
                state.B[v] = T
    try:
        res = run.solve(state, f"rejection: without {vd.rejected_text(drop)}", problem=new, live=live)
    except UnobservableError:
        return None
    return new, res


def _reject(run, bad, robust, counts, rejected, start):
    """One rejection round from ``start``; True when something was dropped and re-solved.

    Ambiguous candidates (:func:`.verdict.pick`) are each tried (dropped with the sure ones,
    re-solved); the one leaving the lowest cost is kept and its progress records replayed.
    """
    opt = run.problem.options
    sure, candidates = vd.pick(bad, counts, rejected)
    if candidates:
        tries = [(t, d) for d in candidates for t in [_try(run, start, sure + [d], robust, False)] if t is not None]
        tries = [(t, d) for t, d in tries if t[1].status in ("converged", "stopped")]
        if not tries:
            return False
        (new, res), d = min(tries, key=lambda x: normal.cost(evaluate(x[0][0], x[0][1].state), opt.loss, opt.f_scale))
        drop, replay = sure + [d], True
    elif sure:
        got = _try(run, start, sure, robust, True)
        if got is None:
            return False
        (new, res), drop, replay = got, sure, False
    else:
        return False
    run.commit(res, new, replay)
    rnd = 1 + max((d["round"] for d in rejected), default=0)
    for d in drop:
        ref = robust.get(d["sensor"])
        d = dict(d, round=rnd, reason=f"normalised RMS {d['normalised_rms']:.1f} > {opt.outlier_threshold:g}"
                 + (f" (robust noise {ref:.3g} {d['units']})" if ref else ""))
        rejected.append(d)
    return True


def _noise_round(run, judged, bad, n):
    """Set the estimated sigmas; re-solve when they moved. True when a re-solve was kept."""
    est = {name: v for (name, kind), v in judged.estimated.items() if kind == "main"}
    lim = {name: v for (name, kind), v in judged.estimated.items() if kind == "limit"}
    if bad:  # the gross residuals left would inflate the estimates
        est, lim = judged.robust, None
    saved = _sigmas(run.problem)
    if _set_sigmas(run.problem, est, lim) <= NOISE_TOL:
        return False
    res = run.solve(run.result.state, phase=f"noise estimate {n}", warm=True, check_gauge=False)
    if res.status == "failed":  # keep the last converged estimate and its weights
        run.note(res)
        _restore(run.problem, saved)
        return False
    run.commit(res)
    return True


def calibrate(problem, state, progress=None, should_stop=None):
    """Run the rounds from ``state``; returns an :class:`Outcome`. Raises what :func:`.solver.solve` raises
    (from the first solve)."""
    opt = problem.options
    run = _Run(problem, progress, should_stop)
    counts = detection_counts(problem)
    configured = {s.name: s.sigma_configured or s.sigma for s in problem.sensors}
    run.commit(run.solve(state, between=_early_estimate(problem) if opt.estimate_noise else None))
    rejected, noise_rounds, judged, bad = [], 0, None, []
    rejection_rounds = 0
    while run.result.status == "converged" and not (should_stop and should_stop()):
        judged = _judge(run.problem, run.result.state, run.result.blocks)
        bad, start, ref = vd.gross(judged.detections, opt.outlier_threshold), run.result.state, judged
        worst = judged.detections[0]["normalised_rms"] if judged.detections else 0.0
        if opt.loss == "linear" and worst > CHECK_AT * opt.outlier_threshold:
            check = _robust_check(run, judged)
            if check is not None:
                start, ref = check[0].state, check[1]
                bad = vd.gross(ref.detections, opt.outlier_threshold)
        if bad and opt.reject_outliers and rejection_rounds < MAX_REJECTION_ROUNDS:
            if _reject(run, bad, ref.robust, counts, rejected, start):
                rejection_rounds += 1
                continue
        if opt.estimate_noise and noise_rounds < (1 if bad else MAX_NOISE_ROUNDS):
            noise_rounds += 1
            if _noise_round(run, judged, bad, noise_rounds):
                continue
            noise_rounds -= 1
        break
    problem, res = run.problem, run.result
    if judged is None or res.status != "converged":  # the figures at the returned estimate
        judged = _judge(problem, res.state)
    res.history, res.warnings, res.iterations = run.history, run.warnings, run.it
    verdict = ("converged_with_outliers" if bad else "converged") if res.status == "converged" else res.status
    status = vd.status_of(verdict, bad)
    message = _message(verdict, res, rejected, bad, noise_rounds, opt)
    est, red = judged.estimated, judged.redundancy
    info = {s.name: {"configured": configured[s.name], "estimated": est.get((s.name, "main")),
                     "robust": judged.robust.get(s.name), "redundancy": red.get((s.name, "main")),
                     "limit": s.sigma_limit if (s.name, "limit") in red else None,
                     "limit_estimated": est.get((s.name, "limit")), "limit_redundancy": red.get((s.name, "limit"))}
            for s in problem.sensors}
    if res.history:
        res.history[-1] = dict(res.history[-1], iteration=run.it, status=status, message=message)
        if progress:
            progress(res.history[-1])
    return Outcome(problem, res, verdict, status, message, rejected, bad, judged.detections, info, counts,
                   rejection_rounds)


def _message(verdict, res, rejected, bad, noise_rounds, opt):
    if verdict in ("failed", "stopped"):
        text = res.message
    else:
        text = f"converged after {res.iterations} iterations"
        if opt.estimate_noise:
            text += f", noise estimated per sensor ({noise_rounds} re-solve{'s' if noise_rounds != 1 else ''})"
    if rejected:
        text += f"; rejected {len(rejected)} outlier detection{'s' if len(rejected) > 1 else ''}: " + \
            vd.rejected_text(rejected)
    if bad:
        why = "rejection is off (-nor)" if not opt.reject_outliers else "rejection stopped (limit reached)"
        text += f"; {len(bad)} gross detection{'s' if len(bad) > 1 else ''} left, {why}"
    return text
