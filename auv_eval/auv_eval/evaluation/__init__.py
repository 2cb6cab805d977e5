"""Offline evaluation of recorded runs (``auv-evaluate``): bag reading without ROS, metrics, tables, figures.

Pipeline: run_discovery (which bags, which scenario / controller) -> run_loading (bag_access,
message_arrays, stamp_alignment: NED/FRD arrays aligned on header.stamp) -> run_evaluation
(metrics.py + evaluation_metrics.py) -> report_writing (tables, figures, metrics.json).
"""
