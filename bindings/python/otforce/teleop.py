"""One haptic tick of the teleoperation loop (otforce/teleop.h; physics.md sections 2-5).
One Teleop per thread. The C handle keeps its guidance and governor alive (common.h,
"Ownership"), so closing them first changes nothing. otforce.Session runs a whole rig on
top of it."""
from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, c_double, c_int, c_uint32
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _arrays
from ._arrays import c_double_p as _D
from ._library import Handle, declare_all, opaque, options, result
from .enums import TeleopFault, TeleopFlag
from .frames import Frames, FramesPtr
from .guidance import Governor, GovernorPtr, Guidance, GuidancePtr

_V3 = c_double * 3


class TeleopOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("beam_camera_um", _V3),
                ("haptic_stale_s", c_double), ("stage_stale_s", c_double),
                ("camera_stale_s", c_double), ("max_force_step_N", c_double),
                ("max_tick_gap_s", c_double)]


class TeleopInput(Structure):
    _fields_ = [("struct_size", c_uint32), ("faults", c_uint32), ("time_s", c_double),
                ("stylus_mm", _V3), ("stylus_velocity_mm_s", _V3), ("haptic_age_s", c_double),
                ("stage_age_s", c_double), ("camera_age_s", c_double)]


class TeleopOutput(Structure):
    _fields_ = [("struct_size", c_uint32), ("flags", c_uint32), ("force_N", _V3),
                ("stage_target_um", _V3), ("trapped_um", _V3), ("field_N", _V3),
                ("fixture_N", _V3), ("drag_N", _V3)]


TeleopPtr = opaque("otf_teleop")
declare_all([
    ("otf_teleop_options_init", c_int, [POINTER(TeleopOptions), c_uint32]),
    ("otf_teleop_new", c_int,
     [POINTER(TeleopPtr), GuidancePtr, GovernorPtr, FramesPtr, POINTER(TeleopOptions)]),
    ("otf_teleop_engage", c_int, [TeleopPtr, _D, c_double]),
    ("otf_teleop_disengage", c_int, [TeleopPtr]),
    ("otf_teleop_tick", c_int, [POINTER(TeleopOutput), TeleopPtr, POINTER(TeleopInput)]),
])


@dataclass(frozen=True)
class Tick:
    """One tick's commands: the force for the haptic device (N), the stage target (um),
    the sphere's commanded position (um, sample frame) and the guidance components."""
    force_N: np.ndarray
    stage_target_um: np.ndarray
    trapped_um: np.ndarray
    field_N: np.ndarray
    fixture_N: np.ndarray
    drag_N: np.ndarray
    flags: TeleopFlag


class Teleop(Handle):
    """Teleop(guidance, governor, frames, beam_camera_um=..., haptic_stale_s=0.005,
    stage_stale_s=0.25, camera_stale_s=0.5, max_force_step_N=0.05, max_tick_gap_s=0.05).
    beam_camera_um, where the beam sits in the camera frame, has no default."""

    _kind = "teleop"

    def __init__(self, guidance: Guidance, governor: Governor, frames: Frames,
                 **opts: Any) -> None:
        o = options(TeleopOptions, "otf_teleop_options_init", opts)
        self._create("otf_teleop_new", guidance.ptr, governor.ptr, frames.ptr,
                     ctypes.byref(o))

    def engage(self, stylus_mm: Any, time_s: float) -> None:
        """Engages at stylus_mm (mm) and time_s (s): the stylus origin is re-indexed
        there so the sphere does not jump, the force ramps in and any fault is cleared."""
        s = _arrays.vec3("stylus_mm", stylus_mm)
        self._call("otf_teleop_engage", _arrays.dptr(s), time_s)

    def disengage(self) -> None:
        """Disengages: zero force and the stage held until the next engage."""
        self._call("otf_teleop_disengage")

    def tick(self, time_s: float, stylus_mm: Any, stylus_velocity_mm_s: Any = (0, 0, 0),
             faults: TeleopFault = TeleopFault(0), haptic_age_s: float = 0.0,
             stage_age_s: float = 0.0, camera_age_s: float = 0.0) -> Tick:
        """One 1 kHz tick (otf_teleop_tick) at time_s (s) with the stylus at stylus_mm
        (mm) moving at stylus_velocity_mm_s (mm/s); faults (TeleopFault bits) and the
        ages of the newest haptic, stage and camera readings (haptic_age_s,
        stage_age_s, camera_age_s, s) drive the watchdog. Returns a Tick: the force for
        the device (N) and the stage target (um)."""
        i = result(TeleopInput)
        i.faults, i.time_s = int(faults), time_s
        i.stylus_mm[:] = list(_arrays.vec3("stylus_mm", stylus_mm))
        i.stylus_velocity_mm_s[:] = list(_arrays.vec3("stylus_velocity_mm_s",
                                                      stylus_velocity_mm_s))
        i.haptic_age_s, i.stage_age_s, i.camera_age_s = haptic_age_s, stage_age_s, camera_age_s
        o = result(TeleopOutput)
        self._call("otf_teleop_tick", ctypes.byref(o), ctypes.byref(i), outputs=1)
        return Tick(np.array(o.force_N), np.array(o.stage_target_um), np.array(o.trapped_um),
                    np.array(o.field_N), np.array(o.fixture_N), np.array(o.drag_N),
                    TeleopFlag(o.flags))


Teleop.declare_handle(TeleopPtr)
