"""Typed errors of the optimiser; re-exports the data layer's DatasetError / SelectionError."""
try:  # errors.py belongs to the data layer; keep working before it lands
    from ..errors import AtomError, DatasetError, SelectionError
except ImportError:  # pragma: no cover
    class AtomError(Exception):
        """Base of every error this package raises on bad input."""

    class DatasetError(AtomError):
        """A dataset that is malformed or lacks what the calibration needs."""

    class SelectionError(AtomError):
        """A sensor / collection selection that is invalid or selects nothing."""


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
