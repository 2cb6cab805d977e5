"""Message contract of the auv-mrafc suite: topic table, QoS profiles, numpy<->message conversion and NED/FRD<->ENU/FLU frames.

Importing the package needs no ROS: message classes, rclpy.qos and rosbags are imported inside the
functions that build messages, QoS profiles or bag bytes. Import each name from its module (one
home per name): topics (table), qos (profiles), frames (NED/ENU maths, frame ids), conversions
(numpy <-> messages, stamps), vector_layouts (element orders), recording_layout, cdr (serialization
and canonical bag bytes), cdr_layout (the CDR walker), config_loading, ros_runtime (rclpy runtime).
"""
