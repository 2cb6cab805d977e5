"""6-DOF Fossen AUV plant (model, integrators, thruster allocation) and the simulator, disturbance and noise nodes."""
