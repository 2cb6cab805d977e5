"""Experiment runner, rosbag2 recorder and offline evaluation (RMS tables, figures) for the auv-mrafc suite."""
