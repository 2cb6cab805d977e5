"""LQR, MRAC and MRAFC trajectory-tracking controllers (pure core) and the controller node."""
