"""The demo robot and its simulator (pure Python): description generator, scenario of stops,
camera renderer, LiDAR ray casters, ground truth and the dataset maker. The ROS adapters that
stream it (simulator, demo runner) live in ``nodes``. The stops: ``demo.scenario.scenario()``."""
from .config import CONFIG_FILE, NOMINAL_URDF, TRUE_URDF, DemoError, demo_config, demo_pattern
from .maker import make_dataset
from .scenario import Stop
from .sim import DemoSim
from .stream import Stream
from .truth import ground_truth

__all__ = ["CONFIG_FILE", "NOMINAL_URDF", "TRUE_URDF", "DemoError", "demo_config", "demo_pattern", "make_dataset",
           "Stop", "DemoSim", "Stream", "ground_truth"]
