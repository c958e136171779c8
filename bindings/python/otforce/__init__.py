"""otforce: Python bindings for libotforce, the haptic optical-tweezers library.

Pure Python over the C ABI (ctypes). The library loaded is OTFORCE_LIBRARY if set, else
the copy that ``pip install ./bindings/python`` put inside this package, else the source
tree's build directories, pkg-config or the dynamic linker; see _library.py.
Every failing call raises OtfError with the library's status code and message.
The device drivers are their own library, loaded by ``from otforce import drivers``.
"""
__version__ = "0.1.0"

from ._library import (LibraryNotFoundError, OtfError, VersionMismatchError,  # noqa: E402
                       library_version)
from .enums import (AxisBit, EscapeDistribution, Frame, GoalKernel,  # noqa: E402
                    GovernorFlag, GuidanceFlag, ObstacleKernel, PlanFallback, PlanOutcome,
                    Role, Shape, SpatialIndex, Status, TeleopFault, TeleopFlag, WallMotion)
from . import physics  # noqa: E402
from .frames import Frames  # noqa: E402
from .scene import Scene  # noqa: E402
from .guidance import Forces, Governor, Guidance, Plan  # noqa: E402
from . import calibration, learning, metrics  # noqa: E402
from .trap import Trap  # noqa: E402
from .teleop import Teleop, Tick  # noqa: E402
from . import vision  # noqa: E402
from .enums import ClassifyChannel, Contrast, ImageModel, PixelFormat, Refine, SphereFlag, SphereKind, ThresholdPolicy  # noqa: E402
from .enums import LearningRows, PsdDetector, PsdQuality, PsdUnits  # noqa: E402
from .session import Session, SessionTick  # noqa: E402
from .enums import (EventKind, FeedbackMode, FinishReason, SessionFlag, SessionInvalid,  # noqa: E402
                    SessionOutcome, SessionSphereFlag)

__all__ = [
    "LibraryNotFoundError", "OtfError", "VersionMismatchError", "library_version",
    "Frame", "GoalKernel", "GovernorFlag", "GuidanceFlag", "ObstacleKernel", "PlanFallback",
    "PlanOutcome", "Role", "Shape", "SpatialIndex", "Status", "WallMotion",
    "physics", "Frames", "Scene", "Guidance", "Governor", "Forces", "Plan",
    "AxisBit", "EscapeDistribution", "TeleopFault", "TeleopFlag",
    "calibration", "learning", "metrics", "Trap", "Teleop", "Tick",
    "vision", "ClassifyChannel", "Contrast", "ImageModel", "PixelFormat", "Refine", "SphereFlag", "SphereKind",
    "ThresholdPolicy",
    "LearningRows", "PsdDetector", "PsdQuality", "PsdUnits",
    "Session", "SessionTick", "EventKind", "FinishReason", "SessionFlag", "SessionInvalid",
    "SessionOutcome", "SessionSphereFlag", "FeedbackMode",
]
