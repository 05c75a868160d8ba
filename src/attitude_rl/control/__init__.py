"""Classical flight software: guidance, MRP feedback PD, torque allocation, wheel FDIR, closed-loop controllers."""

from attitude_rl.control.allocation import allocate
from attitude_rl.control.classical import CONTROLLER_MODES, PDController, make_controller
from attitude_rl.control.fdir import WheelFaultDetector
from attitude_rl.control.guidance import InertialGuidance
from attitude_rl.control.mrp_feedback import MrpFeedback
from attitude_rl.control.sensors import Measurement

__all__ = ["CONTROLLER_MODES", "InertialGuidance", "Measurement", "MrpFeedback", "PDController",
           "WheelFaultDetector", "allocate", "make_controller"]
