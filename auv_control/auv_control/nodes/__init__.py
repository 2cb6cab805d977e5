"""rclpy node of auv_control: the lifecycle controller node; control_logic is its pure decision core."""
