"""rclpy node of auv_guidance: the reference node (reference state per /clock step, latched path)."""
