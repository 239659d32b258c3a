"""Every typed exception of the package; all derive from :class:`AtomError`.

Every exception's message names the key, file or collection at fault, so a node can pass it
unchanged to the panel (``success: false`` + message) and a person can act on it.
"""
from dataclasses import asdict, dataclass

__all__ = ["AtomError", "Problem", "ConfigError", "DatasetError", "SelectionError", "UrdfError",
           "InitialEstimateError", "LabellingError", "CollectError", "CalibrationError", "UnobservableError",
           "ParameterError"]


class AtomError(Exception):
    """Base class of every error this package raises on bad input."""


@dataclass(frozen=True)
class Problem:
    """One validation problem.

    Parameters
    ----------
    key : str
        Dotted key of the offending value in the normalised (version 3) form, e.g.
        ``"calibration_patterns.pattern_1.size"`` or ``"sensors.lidar.modality"``; for a file-level
        problem (unreadable, broken YAML) the file's path.
    message : str
        What was expected and what was found.
    """

    key: str
    message: str

    def as_dict(self):
        """Return ``{"key": ..., "message": ...}`` (the JSON form config_tool prints)."""
        return asdict(self)

    def __str__(self):
        return f"{self.key}: {self.message}"


class ConfigError(AtomError):
    """A config.yml that cannot be loaded, or that is invalid when it must be valid.

    Parameters
    ----------
    problems : list of Problem, or Problem
        Every problem found; ``str(error)`` lists them as ``key: message``, one per line.
    """

    def __init__(self, problems):
        if isinstance(problems, Problem):
            problems = [problems]
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


class DatasetError(AtomError):
    """A dataset.json or side file that is missing, unreadable or malformed, or a bad request
    to the dataset store (e.g. deleting a collection that does not exist)."""


class SelectionError(AtomError):
    """A collection or sensor selection string that is not accepted or selects nothing."""


class UrdfError(AtomError):
    """A robot description that cannot be read or lacks what was asked of it."""


class InitialEstimateError(AtomError):
    """A pose update, sensor name or save request that cannot be honoured."""


class LabellingError(AtomError, ValueError):
    """Input a labelling function cannot work on; the message names what was expected."""


class CollectError(AtomError):
    """A collection that cannot be saved now (missing message, out of sync, missing TF)."""


class ParameterError(AtomError):
    """A node's ROS parameter (``~output``, ``~rate``, ...) of the wrong type or out of range."""


class CalibrationError(AtomError):
    """The calibration cannot be set up or solved as asked."""


class UnobservableError(CalibrationError):
    """The problem is not fully constrained; ``directions`` lists what cannot be estimated.

    Attributes
    ----------
    directions : list of (str, list of str)
        ``(parameter block, [axis names])`` for every unobservable direction, e.g.
        ``("lidar2d", ["tz", "rx"])``.
    """

    def __init__(self, message, directions=()):
        super().__init__(message)
        self.directions = list(directions)
