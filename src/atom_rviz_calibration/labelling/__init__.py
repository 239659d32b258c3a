"""Labelling of sensor data (pure Python): camera corners, 3D LiDAR board points, 2D scan segments.

The collect_data node and the demo dataset maker call these exact functions. Data that does not
show the pattern gives ``detected: False``; input of the wrong kind (an image of the wrong shape,
an unknown pattern type or ArUco dictionary) raises :class:`LabellingError`.
"""
from ..errors import AtomError


class LabellingError(AtomError, ValueError):
    """Input a labelling function cannot work on; the message names what was expected."""
