"""LQR, MRAC and MRAFC trajectory-tracking controllers (pure core) and the controller node.

Pure core (no rclpy): ``make_controller(name, vehicle, config)`` gives a Controller with
``reset(x0)`` and ``update(t, x_meas, eta_ref, nu_ref) -> ControllerOutput``. The LMI synthesis
(cvxpy) is imported lazily, only when gains = "lmi" is requested.
"""
from .controller_factory import CONTROLLER_NAMES, ControllerConfig, load_controller_config, make_controller
from .controller_interface import Controller, ControllerOutput
from .lqr import LqrConfig, LqrController, lqr
from .mrac import MracConfig, MracController
from .mrafc import LmiOptions, MrafcConfig, MrafcController
from .reference_state import ReferenceOptions

__all__ = [
    "CONTROLLER_NAMES", "Controller", "ControllerConfig", "ControllerOutput", "LmiOptions", "LqrConfig",
    "LqrController", "MracConfig", "MracController", "MrafcConfig", "MrafcController", "ReferenceOptions",
    "load_controller_config", "lqr", "make_controller",
]
