"""The rig session (otforce/session.h): one handle for a rig's scene, guidance, governor,
teleop tick and tracker. Camera frames go in with their exposure time (CLOCK_MONOTONIC
seconds, time.monotonic() in Python); ticks turn the stylus, the stage's measurement and
the devices' status into the force and the stage target; events and the outcome say what
happened. Call tick() from one thread and frame() from one thread; the rest from any.

    with Session(stage_um, beam_camera_um=(16, 16, 41.925)) as s:
        s.frame(image, exposure_time_s)           # a few frames, then the task
        s.set_binding(anchor_id, [90.0])
        s.engage()
        out = s.tick(time.monotonic(), stylus_mm)   # 1 kHz
        ...
        s.finish(FinishReason.TIME_LIMIT); print(s.summary().outcome)
"""
from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, c_char_p, c_double, c_int, c_int32, c_size_t, c_uint32, c_uint64, c_void_p
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence

import numpy as np

from . import _arrays
from ._arrays import c_double_p as _D, c_int32_p as _I
from ._library import Handle, _copy_message, _functions, call, declare_all, opaque, options, options_dict, result
from .calibration import EscapeResultStruct
from .enums import (EventKind, FeedbackMode, FinishReason, SessionFlag, SessionInvalid, SessionOutcome,
                    SessionSphereFlag, Role, TeleopFault, TeleopFlag)
from .guidance import GovernorOptions
from .trap import TrapOptions
from .scene import Scene, ScenePtr, grow
from .vision import SphereStruct, _frame, _spheres_in

_V3 = c_double * 3


class SessionOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("engage_buttons", c_int32), ("beam_camera_um", _V3),
                ("pixel_size_um", c_double), ("um_per_mm", c_double), ("travel_min_um", _V3),
                ("travel_max_um", _V3), ("max_speed_um_s", c_double), ("force_max_N", c_double),
                ("damping_N_s_per_mm", c_double), ("device_max_damping_N_s_per_mm", c_double),
                ("haptic_stale_s", c_double), ("stage_stale_s", c_double), ("camera_stale_s", c_double),
                ("period_s", c_double), ("max_force_step_N", c_double), ("max_tick_gap_s", c_double),
                ("max_faulted_share", c_double), ("bind_contact_s", c_double), ("max_latency_s", c_double),
                ("trap_capture_um", c_double), ("reacquire_um", c_double), ("confirm_frames", c_int32),
                ("escape_missed_frames", c_int32), ("max_missed_frames", c_int32), ("reserved0", c_int32),
                ("feedback_mode", c_int32), ("reserved1", c_int32), ("feedback_gain_N_per_pN", c_double),
                ("trap_stiffness_pN_per_um", _V3), ("trap_escape_force_pN", c_double),
                ("trap_radius_um", c_double), ("trap_temperature_c", c_double), ("trap_height_um", c_double),
                ("detector_noise_um", c_double), ("trap_force_drift_pN_per_sqrt_s", c_double),
                ("bead_offset_stale_s", c_double), ("escape_warning_nonlinearity", c_double),
                ("escape_cue_amplitude_N", c_double), ("escape_cue_frequency_hz", c_double),
                ("escape_cue_duration_s", c_double)]


class SessionInput(Structure):
    _fields_ = [("struct_size", c_uint32), ("buttons", c_int32), ("time_s", c_double), ("stylus_mm", _V3),
                ("stylus_velocity_mm_s", _V3), ("haptic_age_s", c_double), ("stage_age_s", c_double),
                ("stage_measured_um", _V3), ("stage_measured_age_s", c_double), ("stage_measured", c_int32),
                ("haptic_status", c_int32), ("stage_status", c_int32), ("camera_status", c_int32),
                ("bead_offset_um", _V3), ("bead_offset_time_s", c_double), ("bead_offset_measured", c_int32),
                ("reserved0", c_int32)]


class SessionOutput(Structure):
    _fields_ = [("struct_size", c_uint32), ("flags", c_uint32), ("force_N", _V3), ("stage_target_um", _V3),
                ("trapped_um", _V3), ("field_N", _V3), ("fixture_N", _V3), ("drag_N", _V3),
                ("lost_periods", c_uint64), ("trap_force_pN", _V3), ("feedback_N", _V3)]


class SessionEventStruct(Structure):
    _fields_ = [("struct_size", c_uint32), ("kind", c_int32), ("device", c_int32), ("status", c_int32),
                ("sphere_id", c_int32), ("reserved0", c_int32), ("time_s", c_double), ("sequence", c_uint64)]


class SessionSummaryStruct(Structure):
    _fields_ = [("struct_size", c_uint32), ("outcome", c_int32), ("valid", c_int32),
                ("invalid_reasons", c_uint32), ("failed_device", c_int32), ("failed_status", c_int32),
                ("trapped_id", c_int32), ("anchor_id", c_int32), ("ticks", c_uint64), ("trial_ticks", c_uint64),
                ("faulted_ticks", c_uint64), ("lost_periods", c_uint64), ("late_ticks", c_uint64),
                ("step_limited_ticks", c_uint64), ("frames", c_uint64), ("frames_refused", c_uint64),
                ("events_dropped", c_uint64), ("first_engage_s", c_double), ("outcome_s", c_double),
                ("last_tick_s", c_double), ("faulted_share", c_double), ("max_faulted_share", c_double),
                ("max_force_step_N", c_double), ("max_tick_gap_s", c_double),
                ("bead_offsets", c_uint64), ("bead_offsets_refused", c_uint64), ("passivity_ticks", c_uint64),
                ("escape_warnings", c_uint64), ("filter_delay_s", c_double), ("filter_noise_pN", c_double),
                ("brownian_force_pN", c_double), ("passivity_energy_mJ", c_double),
                ("passivity_min_energy_mJ", c_double)]


SessionPtr = opaque("otf_session")
declare_all([
    ("otf_session_options_init", c_int, [POINTER(SessionOptions), c_uint32]),
    ("otf_session_options_from_escape", c_int, [POINTER(SessionOptions), POINTER(EscapeResultStruct)]),
    ("otf_governor_options_from_escape", c_int, [POINTER(GovernorOptions), POINTER(EscapeResultStruct)]),
    ("otf_session_options_from_trap", c_int, [POINTER(SessionOptions), POINTER(TrapOptions)]),
    ("otf_session_bead_offset", c_int, [SessionPtr, _D, c_double]),
    ("otf_session_set_feedback", c_int, [SessionPtr, c_int32, c_double]),
    ("otf_session_new", c_int, [POINTER(SessionPtr), _D, POINTER(SessionOptions)]),
    ("otf_session_get_options", c_int, [POINTER(SessionOptions), SessionPtr]),
    ("otf_session_frame", c_int, [POINTER(c_size_t), SessionPtr, c_void_p, c_int32, c_int32, c_size_t,
                                  c_int32, c_double, _D]),
    ("otf_session_detections", c_int, [POINTER(c_size_t), SessionPtr, POINTER(SphereStruct), c_size_t,
                                       c_uint32, c_int32, c_int32, c_double, _D]),
    ("otf_session_set_binding", c_int, [SessionPtr, c_int32, c_int32, _D, c_size_t, c_size_t]),
    ("otf_session_set_goal", c_int, [SessionPtr, c_int32, _D]),
    ("otf_session_engage", c_int, [SessionPtr]),
    ("otf_session_disengage", c_int, [SessionPtr]),
    ("otf_session_tick", c_int, [POINTER(SessionOutput), SessionPtr, POINTER(SessionInput)]),
    ("otf_session_events", c_int, [POINTER(SessionEventStruct), c_size_t, POINTER(c_size_t), SessionPtr,
                                   c_uint32]),
    ("otf_session_finish", c_int, [SessionPtr, c_int32]),
    ("otf_session_get_summary", c_int, [POINTER(SessionSummaryStruct), SessionPtr]),
    ("otf_session_set_device_message", c_int, [SessionPtr, c_int32, c_char_p]),
    ("otf_session_outcome_copy", c_int, [c_char_p, c_size_t, SessionPtr]),
    ("otf_session_spheres", c_int, [_I, _I, _D, _D, _I, c_size_t, POINTER(c_size_t), SessionPtr]),
    ("otf_session_scene", c_int, [POINTER(ScenePtr), SessionPtr]),
    ("otf_session_stage_at", c_int, [_D, SessionPtr, c_double]),
])


@dataclass(frozen=True)
class SessionTick:
    """One tick's commands: the force for the haptic device (N), the stage target (um), the
    trapped sphere's commanded position (um), the guidance components, the teleop and
    session flags, and the haptic periods lost just before this tick."""
    force_N: np.ndarray
    stage_target_um: np.ndarray
    trapped_um: np.ndarray
    field_N: np.ndarray
    fixture_N: np.ndarray
    drag_N: np.ndarray
    flags: int
    lost_periods: int
    trap_force_pN: np.ndarray  # the filtered optical force on the bead (pN)
    feedback_N: np.ndarray     # the trap channel added to the guidance (N)

    @property
    def teleop_flags(self) -> TeleopFlag:
        """The otf_teleop_flag bits of flags (engaged, faulted, saturated, ...)."""
        return TeleopFlag(self.flags & 0x3F)

    @property
    def session_flags(self) -> SessionFlag:
        """The otf_session_flag bits of flags (late, escaped, bound, finished, no task)."""
        return SessionFlag(self.flags & ~0x3F)


@dataclass(frozen=True)
class Event:
    """One event of the session's queue: its kind; for a fault or its clearing the device
    (TeleopFault bit) and its otf_status; the sphere concerned (bound, escaped, added,
    lost); the time (s, the tick's or the frame's exposure); and the sequence number (1, 2,
    ...; a gap is an event the full queue dropped)."""
    kind: EventKind
    device: TeleopFault
    status: int
    sphere_id: int
    time_s: float
    sequence: int


@dataclass(frozen=True)
class KnownSphere:
    """A sphere the session knows: its session id, role, centre on the coverslip (um, sample
    frame), radius (um) and flags (in view, seen in the last frame, held)."""
    id: int
    role: Role
    position_um: np.ndarray
    radius_um: float
    flags: SessionSphereFlag


@dataclass(frozen=True)
class Summary:
    """otf_session_summary (session.h): the outcome; valid, whether the trial's measures
    may be used, and invalid_reasons, why not; for a device failure the device and its
    otf_status; the task's sphere ids; the counts of ticks, trial ticks (from the first
    engage), faulted ticks, lost haptic periods, late and step-limited ticks, frames used
    and refused and events dropped; the times (s) of the first engage, the outcome and the
    last tick (NaN when none); faulted_share and its limit; the largest force change
    between ticks (N) and the longest time between ticks (s); measured trap force: offsets
    taken and refused, ticks the passivity controller acted, escape warnings, the filter's
    delay (s) and leftover noise (pN), the Brownian force it removes (pN), and the passivity
    observer's energy now and at its lowest (mJ)."""
    outcome: SessionOutcome
    valid: bool
    invalid_reasons: SessionInvalid
    failed_device: TeleopFault
    failed_status: int
    trapped_id: int
    anchor_id: int
    ticks: int
    trial_ticks: int
    faulted_ticks: int
    lost_periods: int
    late_ticks: int
    step_limited_ticks: int
    frames: int
    frames_refused: int
    events_dropped: int
    first_engage_s: float
    outcome_s: float
    last_tick_s: float
    faulted_share: float
    max_faulted_share: float
    max_force_step_N: float
    max_tick_gap_s: float
    bead_offsets: int
    bead_offsets_refused: int
    passivity_ticks: int
    escape_warnings: int
    filter_delay_s: float
    filter_noise_pN: float
    brownian_force_pN: float
    passivity_energy_mJ: float
    passivity_min_energy_mJ: float


def _escape_struct(escape: Any) -> Any:
    """An otf_escape_result from calibration.escape_calibrate()'s fit (or the struct)."""
    return escape if isinstance(escape, EscapeResultStruct) else escape.struct()


def governor_options_from_escape(escape: Any) -> dict:
    """Governor(**governor_options_from_escape(fit)): the speed limit of an escape fit."""
    o = options(GovernorOptions, "otf_governor_options_init", {})
    call("otf_governor_options_from_escape", ctypes.byref(o), ctypes.byref(_escape_struct(escape)))
    return options_dict(o)


def _point_or_nan(name: str, value: Any) -> Any:
    if value is None:
        return _arrays.dptr(np.full(3, np.nan))
    return _arrays.dptr(_arrays.vec3(name, value))


class Session(Handle):
    """Session(stage_um, beam_camera_um=..., escape=None, **options): the stage's position
    now and the options of otf_session_options as keywords; beam_camera_um is required.
    escape, an escape fit (calibration.escape_calibrate), sets the speed limit and the
    damping (otf_session_options_from_escape). trap, a trap.Trap or trap options dict, sets
    the measured-force calibration (otf_session_options_from_trap); feedback_mode (a
    FeedbackMode) and feedback_gain_N_per_pN turn the measured force on."""

    _kind = "session"

    def __init__(self, stage_um: Any, escape: Any = None, trap: Any = None, **opts: Any) -> None:
        o = options(SessionOptions, "otf_session_options_init", opts)
        if escape is not None:
            call("otf_session_options_from_escape", ctypes.byref(o), ctypes.byref(_escape_struct(escape)))
        if trap is not None:
            t = options(TrapOptions, "otf_trap_options_init", trap if isinstance(trap, dict) else trap.options)
            call("otf_session_options_from_trap", ctypes.byref(o), ctypes.byref(t))
        self._stage0 = _arrays.vec3("stage_um", stage_um)
        self._create("otf_session_new", _arrays.dptr(self._stage0), ctypes.byref(o))

    @property
    def options(self) -> dict:
        """The session's options (otf_session_options) as a dict."""
        o = result(SessionOptions)
        self._call("otf_session_get_options", ctypes.byref(o), outputs=1)
        return options_dict(o)

    # --- the camera thread ------------------------------------------------------------

    def frame(self, image: Any, exposure_time_s: float, stage_um: Any = None) -> int:
        """One camera frame (2-D uint8 or uint16) exposed at exposure_time_s, with the
        stage at stage_um then (None: from the session's history). Returns how many
        spheres the session knows."""
        pixels, fmt, stride = _frame("image", image)
        count = c_size_t()
        self._call("otf_session_frame", ctypes.byref(count), pixels.ctypes.data_as(c_void_p), pixels.shape[1],
                   pixels.shape[0], stride, int(fmt), float(exposure_time_s),
                   _point_or_nan("stage_um", stage_um), outputs=1)
        return count.value

    def detections(self, spheres: Sequence[Any], width: int, height: int, exposure_time_s: float,
                   stage_um: Any = None) -> int:
        """frame() for detections made elsewhere: vision Sphere tuples or (x_px, y_px,
        radius_px[, kind]) rows in camera pixels of a width x height frame."""
        array = _spheres_in(spheres)
        count = c_size_t()
        self._call("otf_session_detections", ctypes.byref(count), array, len(spheres),
                   ctypes.sizeof(SphereStruct), int(width), int(height), float(exposure_time_s),
                   _point_or_nan("stage_um", stage_um), outputs=1)
        return count.value

    # --- the control thread -----------------------------------------------------------

    def spheres(self) -> List[KnownSphere]:
        """The spheres the session knows, sorted by id (KnownSphere)."""
        def attempt(capacity: int) -> List[KnownSphere]:
            ids = np.zeros(capacity, np.int32)
            roles = np.zeros(capacity, np.int32)
            flags = np.zeros(capacity, np.int32)
            xyz = np.zeros((capacity, 3))
            radius = np.zeros(capacity)
            n = c_size_t()
            self._call("otf_session_spheres", _arrays.iptr(ids), _arrays.iptr(roles), _arrays.dptr(xyz),
                       _arrays.dptr(radius), _arrays.iptr(flags), capacity, ctypes.byref(n), outputs=7)
            return [KnownSphere(int(ids[i]), Role(int(roles[i])), xyz[i].copy(), float(radius[i]),
                                SessionSphereFlag(int(flags[i]))) for i in range(n.value)]
        return grow(attempt)

    def set_binding(self, anchor_id: int, angles_deg: Sequence[float], site: int = 0,
                    trapped_id: int = 0) -> None:
        """The task: bind the sphere the beam holds (or trapped_id) to anchor_id."""
        angles = _arrays.vector("angles_deg", angles_deg)
        self._call("otf_session_set_binding", int(trapped_id), int(anchor_id), _arrays.dptr(angles),
                   len(angles), int(site))

    def set_goal(self, goal_um: Any, trapped_id: int = 0) -> None:
        """The task: steer the sphere the beam holds (or trapped_id) to goal_um (um), which
        must lie where the stage's travel can take it. No binding."""
        goal = _arrays.vec3("goal_um", goal_um)
        self._call("otf_session_set_goal", int(trapped_id), _arrays.dptr(goal))

    def engage(self) -> None:
        """The operator's explicit engage: the next tick re-indexes the stylus and ramps the
        force in. Raises once the session has an outcome, or without a task."""
        self._call("otf_session_engage")

    def disengage(self) -> None:
        """The clutch: zero force and a held stage from the next tick until an engage."""
        self._call("otf_session_disengage")

    def events(self, capacity: int = 256) -> List[Event]:
        """Takes up to capacity events off the queue, oldest first."""
        array = (SessionEventStruct * max(1, capacity))()
        n = c_size_t()
        self._call("otf_session_events", array, capacity, ctypes.byref(n), ctypes.sizeof(SessionEventStruct),
                   outputs=3)
        out = []
        for e in array[:n.value]:
            out.append(Event(EventKind(e.kind), TeleopFault(e.device), e.status, e.sphere_id, e.time_s,
                             e.sequence))
        return out

    def finish(self, reason: FinishReason = FinishReason.TIME_LIMIT) -> None:
        """Ends the session for reason unless it has an outcome already (bound, escaped,
        device failure); zero force and a held stage from the next tick."""
        self._call("otf_session_finish", int(reason))

    def summary(self) -> Summary:
        """The outcome and the counts so far (Summary)."""
        s = result(SessionSummaryStruct)
        self._call("otf_session_get_summary", ctypes.byref(s), outputs=1)
        rest = [getattr(s, f) for f, _ in SessionSummaryStruct._fields_[5:]]
        return Summary(SessionOutcome(s.outcome), bool(s.valid), SessionInvalid(s.invalid_reasons),
                       TeleopFault(s.failed_device), *rest)

    @property
    def outcome_text(self) -> str:
        """The outcome in words, e.g. "device failure: stage: <the driver's message>"."""
        return _copy_message(_functions["otf_session_outcome_copy"], self.ptr)

    def set_device_message(self, device: TeleopFault, message: str) -> None:
        """The driver's message for a device (a TeleopFault bit), named by outcome_text."""
        self._call("otf_session_set_device_message", int(device), message.encode("utf-8"))

    def scene(self) -> Scene:
        """A reference to the session's scene (binding sites, trial metrics); read it only."""
        scene = Scene.__new__(Scene)  # a handle made by the session, not by otf_scene_new
        out = ScenePtr()
        self._call("otf_session_scene", ctypes.byref(out), outputs=1)
        scene._ptr = out
        return scene

    def stage_at(self, time_s: float) -> np.ndarray:
        """Where the session places the stage at time_s (s): (3,) um."""
        out = np.zeros(3)
        self._call("otf_session_stage_at", _arrays.dptr(out), float(time_s), outputs=1)
        return out

    def set_feedback(self, mode: FeedbackMode, gain_N_per_pN: float) -> None:
        """What the operator feels from the next tick: the mode and the gain (N per pN)."""
        self._call("otf_session_set_feedback", int(mode), float(gain_N_per_pN))

    def bead_offset(self, offset_um: Any, time_s: float) -> None:
        """A measured bead offset from the beam (um) at time_s (time.monotonic()), from a
        thread of its own (a camera ROI); the next tick takes it."""
        self._call("otf_session_bead_offset", _arrays.dptr(_arrays.vec3("offset_um", offset_um)),
                   float(time_s))

    # --- the haptic thread ------------------------------------------------------------

    def tick(self, time_s: float, stylus_mm: Any, stylus_velocity_mm_s: Any = (0, 0, 0), buttons: int = 0,
             haptic_age_s: float = 0.0, stage_age_s: float = 0.0, stage_measured_um: Optional[Any] = None,
             stage_measured_age_s: float = 0.0, haptic_status: int = 0, stage_status: int = 0,
             camera_status: int = 0, bead_offset_um: Optional[Any] = None,
             bead_offset_time_s: Optional[float] = None) -> SessionTick:
        """One haptic tick (otf_session_tick) at time_s (s, time.monotonic()): the stylus at
        stylus_mm (mm) moving at stylus_velocity_mm_s (mm/s) with its buttons (bit 0
        engages); the ages (s) of the stylus sample and of the stage's last acknowledged
        command; the stage's newest measured position (um) and its age (s), if any; and
        each device's otf_status (0 while healthy); the bead's measured offset from the beam
        (um) and its time (s; default time_s), if any. Never raises for a faulted device:
        the force is then zero."""
        i = result(SessionInput)
        i.time_s, i.buttons = float(time_s), int(buttons)
        i.stylus_mm[:] = list(_arrays.vec3("stylus_mm", stylus_mm))
        i.stylus_velocity_mm_s[:] = list(_arrays.vec3("stylus_velocity_mm_s", stylus_velocity_mm_s))
        i.haptic_age_s, i.stage_age_s = float(haptic_age_s), float(stage_age_s)
        if stage_measured_um is not None:
            i.stage_measured_um[:] = list(_arrays.vec3("stage_measured_um", stage_measured_um))
            i.stage_measured_age_s, i.stage_measured = float(stage_measured_age_s), 1
        i.haptic_status, i.stage_status, i.camera_status = int(haptic_status), int(stage_status), int(camera_status)
        if bead_offset_um is not None:
            i.bead_offset_um[:] = list(np.asarray(bead_offset_um, dtype=float).reshape(3))
            i.bead_offset_time_s = float(time_s if bead_offset_time_s is None else bead_offset_time_s)
            i.bead_offset_measured = 1
        o = result(SessionOutput)
        self._call("otf_session_tick", ctypes.byref(o), ctypes.byref(i), outputs=1)
        return SessionTick(np.array(o.force_N), np.array(o.stage_target_um), np.array(o.trapped_um),
                           np.array(o.field_N), np.array(o.fixture_N), np.array(o.drag_N), int(o.flags),
                           int(o.lost_periods), np.array(o.trap_force_pN), np.array(o.feedback_N))


Session.declare_handle(SessionPtr)
