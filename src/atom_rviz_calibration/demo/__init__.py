"""The demo robot and its simulator (pure Python): description generator, scenario of stops,
camera renderer, LiDAR ray casters and the dataset maker. ROS adapters live in ``nodes``."""
