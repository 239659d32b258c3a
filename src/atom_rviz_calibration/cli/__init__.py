"""Command-line programs: calibrate, evaluate, config_tool, and calibrate's flag definitions."""
