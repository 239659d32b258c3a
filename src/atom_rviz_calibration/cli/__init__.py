"""The command-line programs, one module each (scripts/ call their ``main``):

- ``cli.calibrate``: the calibrate command; its flags are defined once, in ``cli.flags``
  (argparse and ``--describe-flags`` are built from them); ``cli.progress`` reports progress
  (stdout, and /calibrate/progress when a ROS master is up);
- ``cli.evaluate``: the evaluate command;
- ``cli.config_tool``: load / validate / save a config.yml for the panel (one JSON answer).

Importing this package imports none of them: config_tool runs on every panel validation and must
start without the optimiser's numpy / OpenCV.
"""
