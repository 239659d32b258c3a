"""Loading the robot description a calibration config names (URDF or xacro), for the nodes."""
import os

from ..errors import UrdfError
from .urdf import Robot, expand_xacro

__all__ = ["load_description"]


def load_description(cfg_data, param_text=None):
    """The config's robot description, from its ``description_file`` or else ``param_text``.

    Parameters
    ----------
    cfg_data : dict
        Normalised config (``CalibrationConfig.data``): ``description_path`` / ``description_file``.
    param_text : str, optional
        The ``robot_description`` parameter's URDF, used when the file cannot be read.

    Returns
    -------
    (Robot, str, str, str or None)
        ``(robot, source_text, expanded_urdf, path)``: ``source_text`` is the file as written
        (xacro or URDF) so that saving keeps it byte for byte; ``path`` is None for the parameter.

    Raises
    ------
    UrdfError
        Neither the file nor the parameter is there, or the description does not parse / expand.
    """
    path = cfg_data.get("description_path") or cfg_data.get("description_file")
    if path and os.path.isfile(path):
        with open(path, encoding="utf-8") as f:
            text = f.read()
        expanded = expand_xacro(path) if path.endswith(".xacro") else text
        return Robot(expanded, source=path), text, expanded, path
    if param_text:
        return Robot(param_text, source="robot_description"), param_text, param_text, None
    raise UrdfError(f"robot description: config description_file '{path}' does not exist "
                    "and the robot_description parameter is not set")
