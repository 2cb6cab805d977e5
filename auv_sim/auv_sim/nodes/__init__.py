"""rclpy nodes of auv_sim (simulator, disturbance injector, noise injector) and their pure helpers.

Node modules import rclpy; scenario_sections and step_semantics do not (testable without ROS).
"""
