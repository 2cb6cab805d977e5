"""Message contract of the auv-mrafc suite: topic table, QoS profiles, numpy<->message conversion and NED/FRD<->ENU/FLU frames."""
