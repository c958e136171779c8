"""The C enums, as Python enums. tests/test_signatures.py checks every value against the
headers."""
from enum import IntEnum, IntFlag


class Status(IntEnum):          # otf_status (common.h)
    OK = 0
    E_NULL = -1
    E_INVALID_ARG = -2
    E_DOMAIN = -3
    E_STRUCT_SIZE = -4
    E_CAPACITY = -5
    E_NO_MEMORY = -6
    E_INTERNAL = -7
    E_TIMEOUT = -8
    E_PROTOCOL = -9
    E_DEVICE = -10
    E_DISCONNECTED = -11
    E_STALLED = -12
    E_FAULTED = -13
    E_IO = -14
    E_END_OF_STREAM = -15


class Frame(IntEnum):           # otf_frame (frames.h)
    SAMPLE_UM = 0
    IMAGE_PX = 1
    HAPTIC_MM = 2


class WallMotion(IntEnum):      # otf_wall_motion (physics.h)
    PARALLEL = 0
    PERPENDICULAR = 1


class Role(IntEnum):            # otf_role (scene.h)
    ANCHOR = 0
    MOBILE = 1
    OBSTACLE = 2
    TRAPPED = 3


class Shape(IntEnum):           # otf_shape (scene.h)
    SPHERE = 0
    CAPSULE = 1
    BOX = 2


class SpatialIndex(IntEnum):    # otf_spatial_index (scene.h)
    GRID = 0
    NONE = 1


class GoalKernel(IntEnum):      # otf_goal_kernel (guidance.h)
    PARABOLIC = 0
    CONICAL = 1


class ObstacleKernel(IntEnum):  # otf_obstacle_kernel (guidance.h)
    CUBIC = 0
    FIRAS = 1


class GuidanceFlag(IntFlag):    # otf_guidance_flag (guidance.h)
    SATURATED = 1
    FIXTURE_ACTIVE = 2
    CONTACT = 4
    ZEROED = 8


class GovernorFlag(IntFlag):    # otf_governor_flag (governor.h)
    SPEED_LIMITED = 1
    TRAVEL_CLAMPED = 2
    DT_CLAMPED = 4


class PlanOutcome(IntEnum):     # otf_plan_outcome (planner.h)
    REACHED = 0
    STALLED = 1
    DETOURED = 2
    STEP_LIMIT = 3


class PlanFallback(IntEnum):    # otf_plan_fallback (planner.h)
    NONE = 0
    ASTAR = 1


class EscapeDistribution(IntEnum):  # otf_escape_distribution (calibration.h)
    NORMAL = 0
    LOGISTIC = 1


class PsdDetector(IntEnum):     # otf_psd_detector (calibration.h)
    NONE = 0
    DIODE = 1
    CAMERA = 2


class PsdUnits(IntEnum):        # otf_psd_units (calibration.h)
    UM = 0
    NM = 1
    VOLTS = 2


class PsdQuality(IntFlag):      # otf_psd_quality (calibration.h)
    CORNER_OUTSIDE_BAND = 1
    CORNER_UNDETERMINED = 2
    MODEL_MISFIT = 4
    DIFFUSION_IMPLAUSIBLE = 8
    LOW_BACKING = 16
    DIFFUSION_OFF = 32


class LearningRows(IntEnum):    # otf_learning_rows (learning.h)
    TRIAL_MEANS = 0
    ALL_ROWS = 1


class TeleopFault(IntFlag):     # otf_teleop_fault (teleop.h)
    HAPTIC = 1
    STAGE = 2
    CAMERA = 4
    LOOP = 8


class TeleopFlag(IntFlag):      # otf_teleop_flag (teleop.h)
    ENGAGED = 1
    FAULTED = 2
    SATURATED = 4
    SPEED_LIMITED = 8
    TRAVEL_CLAMPED = 16
    STEP_LIMITED = 32


class SessionOutcome(IntEnum):  # otf_session_outcome (session.h)
    RUNNING = 0
    NEVER_RAN = 1
    BOUND = 2
    ESCAPED = 3
    TIME_LIMIT = 4
    DEVICE_FAILURE = 5
    INTERRUPTED = 6


class FinishReason(IntEnum):    # otf_session_finish_reason (session.h)
    TIME_LIMIT = 1
    INTERRUPTED = 2


class SessionInvalid(IntFlag):  # otf_session_invalid (session.h)
    FAULTED_SHARE = 1
    DEVICE_LOST = 2
    INTERRUPTED = 4
    NEVER_RAN = 8
    RUNNING = 16


class SessionFlag(IntFlag):     # otf_session_flag (session.h)
    LATE = 64
    ESCAPED = 128
    BOUND = 256
    FINISHED = 512
    NO_TASK = 1024
    TRAP_STALE = 2048
    ESCAPE_WARNING = 4096
    PASSIVITY = 8192


class FeedbackMode(IntEnum):    # otf_feedback_mode (session.h)
    GUIDANCE = 0
    TRAP = 1
    BOTH = 2


class EventKind(IntEnum):       # otf_session_event_kind (session.h)
    ENGAGED = 1
    DISENGAGED = 2
    BOUND = 3
    ESCAPED = 4
    FAULT = 5
    CLEARED = 6
    SPHERE_ADDED = 7
    SPHERE_LOST = 8
    FINISHED = 9


class SessionSphereFlag(IntFlag):  # otf_session_sphere_flag (session.h)
    IN_VIEW = 1
    SEEN = 2
    HELD = 4


class PixelFormat(IntEnum):      # otf_pixel_format (vision.h)
    GRAY8 = 8
    GRAY16 = 16


class SphereKind(IntEnum):       # otf_sphere_kind (vision.h)
    UNKNOWN = 0
    ANCHOR = 1
    MOBILE = 2


class ThresholdPolicy(IntEnum):  # otf_threshold_policy (vision.h)
    AUTO = 0
    FIXED = 1


class ClassifyChannel(IntEnum):  # otf_classify_channel (vision.h)
    INTENSITY = 0
    FLUORESCENCE = 1
    NONE = 2


class ImageModel(IntEnum):       # otf_image_model (vision.h)
    BRIGHT_DISC = 0
    DARK_DISC = 1
    DARK_RING = 2
    BRIGHT_RING = 3
    DOME = 4


class Contrast(IntEnum):         # otf_contrast (vision.h)
    AUTO = 0
    BRIGHT = 1
    DARK = 2
    RING = 3


class Refine(IntEnum):           # otf_refine (vision.h)
    PROFILE = 0
    RADIAL = 1


class SphereFlag(IntFlag):       # otf_sphere_flag (vision.h)
    NO_SIGMA = 1
    AT_EDGE = 2
    NO_FIT = 4


class AxisBit(IntFlag):         # otf_axis_bit (drivers: device.h)
    X = 1
    Y = 2
    Z = 4


class CameraTiming(IntEnum):    # otf_camera_timing (drivers: camera.h)
    EXACT = 0
    DRIVER = 1
    ARRIVAL = 2
    RECORDED = 3


class DetectorLimit(IntEnum):   # otf_detector_limit (drivers: detector.h)
    MAX_CHANNELS = 8


class DetectorUnit(IntEnum):    # otf_detector_value_unit (drivers: detector.h)
    VOLTS = 0
    UM = 1


class SimClock(IntEnum):        # otf_sim_clock (drivers: sim.h)
    REAL = 0
    MANUAL = 1


class SimSpecimen(IntEnum):     # otf_sim_specimen (drivers: sim.h)
    DEFAULT = 0
    EMPTY = 1


class SimEventKind(IntEnum):    # otf_sim_event_kind (drivers: sim.h)
    TRAPPED = 1
    RELEASED = 2
    BOUND = 3
    ESCAPED = 4
    PRESSED = 5


class SimScreen(IntFlag):       # otf_sim_screen (drivers: sim.h)
    ENGAGED = 1
    FAULT = 2


# C enum name -> (Python enum, prefix of its C members), for the signature test.
C_ENUMS = {
    "otf_status": (Status, "OTF_"),
    "otf_frame": (Frame, "OTF_FRAME_"),
    "otf_wall_motion": (WallMotion, "OTF_WALL_"),
    "otf_role": (Role, "OTF_ROLE_"),
    "otf_shape": (Shape, "OTF_SHAPE_"),
    "otf_spatial_index": (SpatialIndex, "OTF_INDEX_"),
    "otf_goal_kernel": (GoalKernel, "OTF_GOAL_"),
    "otf_obstacle_kernel": (ObstacleKernel, "OTF_OBSTACLE_"),
    "otf_guidance_flag": (GuidanceFlag, "OTF_GUIDANCE_"),
    "otf_governor_flag": (GovernorFlag, "OTF_GOVERNOR_"),
    "otf_plan_outcome": (PlanOutcome, "OTF_PLAN_"),
    "otf_plan_fallback": (PlanFallback, "OTF_PLAN_FALLBACK_"),
    "otf_escape_distribution": (EscapeDistribution, "OTF_ESCAPE_"),
    "otf_psd_detector": (PsdDetector, "OTF_PSD_DETECTOR_"),
    "otf_psd_units": (PsdUnits, "OTF_PSD_UNITS_"),
    "otf_psd_quality": (PsdQuality, "OTF_PSD_"),
    "otf_learning_rows": (LearningRows, "OTF_LEARNING_"),
    "otf_teleop_fault": (TeleopFault, "OTF_TELEOP_FAULT_"),
    "otf_teleop_flag": (TeleopFlag, "OTF_TELEOP_"),
    "otf_pixel_format": (PixelFormat, "OTF_PIXEL_"),
    "otf_sphere_kind": (SphereKind, "OTF_SPHERE_"),
    "otf_threshold_policy": (ThresholdPolicy, "OTF_THRESHOLD_"),
    "otf_classify_channel": (ClassifyChannel, "OTF_CLASSIFY_"),
    "otf_image_model": (ImageModel, "OTF_MODEL_"),
    "otf_contrast": (Contrast, "OTF_CONTRAST_"),
    "otf_refine": (Refine, "OTF_REFINE_"),
    "otf_sphere_flag": (SphereFlag, "OTF_SPHERE_"),
    "otf_session_outcome": (SessionOutcome, "OTF_OUTCOME_"),
    "otf_session_finish_reason": (FinishReason, "OTF_FINISH_"),
    "otf_feedback_mode": (FeedbackMode, "OTF_FEEDBACK_"),
    "otf_session_invalid": (SessionInvalid, "OTF_INVALID_"),
    "otf_session_flag": (SessionFlag, "OTF_SESSION_"),
    "otf_session_event_kind": (EventKind, "OTF_EVENT_"),
    "otf_session_sphere_flag": (SessionSphereFlag, "OTF_SPHERE_"),
}
# The drivers library's own enums (drivers/include/otforce/).
C_DRIVER_ENUMS = {"otf_axis_bit": (AxisBit, "OTF_AXIS_"),
                  "otf_detector_limit": (DetectorLimit, "OTF_DETECTOR_"),
                  "otf_detector_value_unit": (DetectorUnit, "OTF_DETECTOR_UNIT_"),
                  "otf_camera_timing": (CameraTiming, "OTF_CAMERA_TIMING_"),
                  "otf_sim_clock": (SimClock, "OTF_SIM_CLOCK_"),
                  "otf_sim_specimen": (SimSpecimen, "OTF_SIM_SPECIMEN_"),
                  "otf_sim_event_kind": (SimEventKind, "OTF_SIM_EVENT_"),
                  "otf_sim_screen": (SimScreen, "OTF_SIM_SCREEN_")}
