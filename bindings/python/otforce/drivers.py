"""The device drivers (libotforce_drivers: otforce/stage.h, haptic.h, camera.h, detector.h,
sim.h): a stage, a haptic device, a camera and a position detector opened by URI
(otforce/device.h), e.g. Stage("sim:"), Haptic("sim:?script=circle"),
Camera("file:///data/run1/frame_*.png"), Detector("comedi:///dev/comedi0?channels=0,1"),
and the simulated rig the sim: devices share (SimWorld).

The library is found like libotforce: OTFORCE_DRIVERS_LIBRARY, the source tree's
build/*/drivers, pkg-config otforce_drivers, this Python's prefix, the dynamic linker.
It is loaded on first import of this module, so libotforce alone suffices for the rest of
the package. A device failure raises OtfError (E_TIMEOUT, E_PROTOCOL, ...) and faults the
handle: later commands raise E_FAULTED; reopen to recover. Handles may be shared between
threads (the library serialises their calls)."""
from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, c_char_p, c_double, c_int, c_int32, c_size_t
from ctypes import c_uint32, c_uint64, c_uint8, c_void_p
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _arrays
from ._arrays import c_double_p as _D
from ._library import Handle, _load, call, check, declare, declare_all, opaque, options, result
from .enums import AxisBit, CameraTiming, DetectorLimit, DetectorUnit, PixelFormat, SimClock, SimEventKind, SimScreen, SimSpecimen
from .enums import SphereKind, Status

lib = _load("libotforce_drivers.so.0", "OTFORCE_DRIVERS_LIBRARY", "drivers",
            "otforce_drivers", "otforce_drivers")


class StageOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("timeout_s", c_double), ("measure_period_s", c_double)]


class StageStreamStatus(Structure):
    _fields_ = [("struct_size", c_uint32), ("measured", c_int32), ("measured_xyz_um", c_double * 3),
                ("measured_time_s", c_double), ("measured_age_s", c_double), ("measurements", c_uint64),
                ("acked_xyz_um", c_double * 3), ("acked_time_s", c_double), ("command_age_s", c_double),
                ("busy", c_int32), ("reserved0", c_int32), ("now_s", c_double)]


class HapticOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("timeout_s", c_double)]


class CameraOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("timeout_s", c_double)]


class CameraFrame(Structure):
    _fields_ = [("struct_size", c_uint32), ("timing", c_int32), ("exposure_time_s", c_double),
                ("exposure_s", c_double), ("source_time_s", c_double), ("index", c_uint64),
                ("dropped", c_uint64), ("origin_x_px", c_int32), ("origin_y_px", c_int32)]


class DetectorOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("timeout_s", c_double), ("beam_camera_um", c_double * 3),
                ("pixel_size_um", c_double)]


class DetectorSample(Structure):
    _fields_ = [("struct_size", c_uint32), ("channel_count", c_int32), ("time_s", c_double),
                ("index", c_uint64), ("skipped", c_uint64), ("saturated", c_uint32), ("reserved0", c_int32),
                ("undetected", c_uint64), ("dropped", c_uint64), ("detect_s", c_double), ("latency_s", c_double)]


class SimWorldOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("clock", c_int32), ("specimen", c_int32),
                ("sensor_width_px", c_int32), ("sensor_height_px", c_int32), ("reserved0", c_int32),
                ("seed", c_uint64), ("pixel_size_um", c_double), ("beam_camera_um", c_double * 3),
                ("stage_start_um", c_double * 3), ("temperature_c", c_double), ("bind_contact_s", c_double),
                ("stiffness_pN_per_um", c_double * 3), ("escape_force_pN", c_double),
                ("operator_um_per_mm", c_double)]


class SimEvent(Structure):
    _fields_ = [("struct_size", c_uint32), ("kind", c_int32), ("sphere_id", c_int32), ("anchor_id", c_int32),
                ("time_s", c_double), ("position_um", c_double * 3)]


StagePtr, HapticPtr, CameraPtr = opaque("otf_stage"), opaque("otf_haptic"), opaque("otf_camera")
DetectorPtr = opaque("otf_detector")
SimWorldPtr = opaque("otf_sim_world")
_I32, _U64 = POINTER(c_int32), POINTER(c_uint64)
_thread_copy = declare("otf_drivers_last_error_copy", c_int, [c_char_p, c_size_t], lib)
declare_all([
    ("otf_stage_options_init", c_int, [POINTER(StageOptions), c_uint32]),
    ("otf_stage_open", c_int, [POINTER(StagePtr), c_char_p, POINTER(StageOptions)]),
    ("otf_stage_travel", c_int, [_D, c_size_t, StagePtr]),
    ("otf_stage_move", c_int, [_D, c_size_t, _I32, StagePtr, _D]),
    ("otf_stage_position", c_int, [_D, c_size_t, StagePtr]),
    ("otf_stage_last_good_position", c_int, [_D, c_size_t, StagePtr]),
    ("otf_stage_fault", c_int, [_I32, StagePtr]),
    ("otf_stage_stream_start", c_int, [StagePtr]),
    ("otf_stage_stream_target", c_int, [StagePtr, _D]),
    ("otf_stage_stream_stats", c_int, [_U64, _U64, _U64, StagePtr]),
    ("otf_stage_stream_stop", c_int, [StagePtr]),
    ("otf_stage_stream_status_get", c_int, [POINTER(StageStreamStatus), StagePtr]),
    ("otf_stage_device_info_copy", c_int, [c_char_p, c_size_t, StagePtr]),
    ("otf_haptic_options_init", c_int, [POINTER(HapticOptions), c_uint32]),
    ("otf_haptic_open", c_int, [POINTER(HapticPtr), c_char_p, POINTER(HapticOptions)]),
    ("otf_haptic_read", c_int, [_D, _D, c_size_t, _I32, HapticPtr]),
    ("otf_haptic_set_force", c_int, [_D, c_size_t, HapticPtr, _D]),
    ("otf_haptic_limits", c_int, [_D, _D, _D, HapticPtr]),
    ("otf_haptic_fault", c_int, [_I32, HapticPtr]),
    ("otf_haptic_device_info_copy", c_int, [c_char_p, c_size_t, HapticPtr]),
    ("otf_camera_options_init", c_int, [POINTER(CameraOptions), c_uint32]),
    ("otf_camera_open", c_int, [POINTER(CameraPtr), c_char_p, POINTER(CameraOptions)]),
    ("otf_camera_frame_size", c_int, [_I32, _I32, CameraPtr]),
    ("otf_camera_grab", c_int, [POINTER(c_uint8), c_size_t, _D, CameraPtr]),
    ("otf_camera_pixel_format", c_int, [_I32, CameraPtr]),
    ("otf_camera_fault", c_int, [_I32, CameraPtr]),
    ("otf_camera_grab_frame", c_int, [c_void_p, c_size_t, c_int32, POINTER(CameraFrame), CameraPtr]),
    ("otf_detector_options_init", c_int, [POINTER(DetectorOptions), c_uint32]),
    ("otf_detector_open", c_int, [POINTER(DetectorPtr), c_char_p, POINTER(DetectorOptions)]),
    ("otf_detector_channel_count", c_int, [_I32, DetectorPtr]),
    ("otf_detector_unit", c_int, [_I32, DetectorPtr]),
    ("otf_detector_channel_name_copy", c_int, [c_char_p, c_size_t, DetectorPtr, c_int32]),
    ("otf_detector_channel_range", c_int, [_D, _D, DetectorPtr, c_int32]),
    ("otf_detector_read", c_int, [_D, c_size_t, POINTER(DetectorSample), DetectorPtr]),
    ("otf_detector_offset_um", c_int, [_D, c_size_t, _D, _D, _D, c_size_t]),
    ("otf_detector_fault", c_int, [_I32, DetectorPtr]),
    ("otf_detector_device_info_copy", c_int, [c_char_p, c_size_t, DetectorPtr]),
    ("otf_sim_world_options_init", c_int, [POINTER(SimWorldOptions), c_uint32]),
    ("otf_sim_world_new", c_int, [POINTER(SimWorldPtr), c_char_p, c_char_p, POINTER(SimWorldOptions)]),
    ("otf_sim_world_find", c_int, [POINTER(SimWorldPtr), c_char_p]),
    ("otf_sim_world_name", c_int, [c_char_p, c_size_t, c_char_p]),
    ("otf_sim_world_add_sphere", c_int, [SimWorldPtr, c_int32, c_int32, _D, c_double]),
    ("otf_sim_world_place_sphere", c_int, [SimWorldPtr, c_int32, _D]),
    ("otf_sim_world_trap", c_int, [_I32, SimWorldPtr]),
    ("otf_sim_world_release", c_int, [SimWorldPtr]),
    ("otf_sim_world_set_goal", c_int, [SimWorldPtr, _D]),
    ("otf_sim_world_show", c_int, [SimWorldPtr, c_uint32]),
    ("otf_sim_world_advance", c_int, [SimWorldPtr, c_double]),
    ("otf_sim_world_time", c_int, [_D, SimWorldPtr]),
    ("otf_sim_world_bead", c_int, [_D, c_size_t, _I32, SimWorldPtr]),
    ("otf_sim_world_sphere", c_int, [_D, c_size_t, _I32, SimWorldPtr, c_int32]),
    ("otf_sim_world_stage", c_int, [_D, c_size_t, SimWorldPtr]),
    ("otf_sim_world_events", c_int, [POINTER(SimEvent), c_size_t, POINTER(c_size_t), _U64, SimWorldPtr,
                                     c_uint32]),
], lib)


class _Device(Handle):
    """A device handle opened by URI with timeout_s (the longest wait for the device)."""

    _options: Any = None

    def __init__(self, uri: str, timeout_s: Optional[float] = None) -> None:
        if not isinstance(uri, str):
            raise TypeError(f"uri must be a str, not {type(uri).__name__}")
        o = options(self._options, f"otf_{self._kind}_options_init",
                    {} if timeout_s is None else {"timeout_s": timeout_s})
        self._create(f"otf_{self._kind}_open", uri.encode("utf-8"), ctypes.byref(o))
        self.uri = uri

    @property
    def fault(self) -> Status:
        """Status.OK while healthy, else the status that faulted the handle."""
        out = c_int32()
        self._call(f"otf_{self._kind}_fault", ctypes.byref(out), outputs=1)
        return Status(out.value)

    @property
    def device_info(self) -> Dict[str, str]:
        """What the device said about itself at open (docs/protocols/): identification,
        versions, status words. Empty for sim:."""
        copy = getattr(lib, f"otf_{self._kind}_device_info_copy")
        n = copy(None, 0, self.ptr)
        buf = ctypes.create_string_buffer(max(n, 0) + 1)
        copy(buf, len(buf), self.ptr)
        lines = buf.value.decode("utf-8", "replace").splitlines()
        return dict(line.split("=", 1) for line in lines if "=" in line)

    def _point(self, name: str) -> np.ndarray:
        out = np.empty(3)
        self._call(name, _arrays.dptr(out), 1, outputs=2)
        return out


class Stage(_Device):
    """The XYZ piezo stage, positions in um (otforce/stage.h)."""

    _kind, _options = "stage", StageOptions

    @property
    def travel(self) -> Tuple[np.ndarray, np.ndarray]:
        """The travel read at open: (min xyz, max xyz) um."""
        out = np.empty((2, 3))
        self._call("otf_stage_travel", _arrays.dptr(out), 2, outputs=2)
        return out[0].copy(), out[1].copy()

    def move(self, target_xyz_um: Any) -> Tuple[np.ndarray, AxisBit]:
        """Moves to a target (clamped to the travel); returns the setpoint sent and the
        axes that were clamped."""
        t = _arrays.vec3("target_xyz_um", target_xyz_um)
        sent, clamped = np.empty(3), c_int32()
        self._call("otf_stage_move", _arrays.dptr(sent), 1, ctypes.byref(clamped),
                   _arrays.dptr(t), outputs=3)
        return sent, AxisBit(clamped.value)

    def position(self) -> np.ndarray:
        """The measured position (um), read from the device."""
        return self._point("otf_stage_position")

    def last_good_position(self) -> np.ndarray:
        """Where a faulted stage holds."""
        return self._point("otf_stage_last_good_position")

    def stream_start(self) -> None:
        """Starts the stream thread, which sends the newest stream_target to the stage
        as fast as the link allows."""
        self._call("otf_stage_stream_start")

    def stream_target(self, target_xyz_um: Any) -> None:
        """Stores the newest target for the stream thread; returns at once."""
        t = _arrays.vec3("target_xyz_um", target_xyz_um)
        self._call("otf_stage_stream_target", _arrays.dptr(t))

    def stream_stats(self) -> Dict[str, int]:
        """Counts of the stream so far: targets stored, moves sent, and targets
        superseded by a newer one before they were sent."""
        n = [c_uint64() for _ in range(3)]
        self._call("otf_stage_stream_stats", *[ctypes.byref(x) for x in n], outputs=3)
        return dict(zip(("targets", "moves", "superseded"), (x.value for x in n)))

    def stream_stop(self) -> None:
        """Stops the stream thread (after its move in flight)."""
        self._call("otf_stage_stream_stop")

    def stream_status(self) -> Dict[str, Any]:
        """The newest measured position (um) with its CLOCK_MONOTONIC time, the newest
        acknowledged setpoint and how long the stage has owed a command (stage.h)."""
        s = result(StageStreamStatus)
        self._call("otf_stage_stream_status_get", ctypes.byref(s), outputs=1)
        return {"measured": bool(s.measured), "measured_xyz_um": np.array(s.measured_xyz_um),
                "measured_time_s": s.measured_time_s, "measured_age_s": s.measured_age_s,
                "measurements": s.measurements, "acked_xyz_um": np.array(s.acked_xyz_um),
                "acked_time_s": s.acked_time_s, "command_age_s": s.command_age_s,
                "busy": bool(s.busy), "now_s": s.now_s}


class Haptic(_Device):
    """The haptic device, positions in mm and forces in N (otforce/haptic.h). close()
    sets the force to zero."""

    _kind, _options = "haptic", HapticOptions

    def read(self) -> Tuple[np.ndarray, np.ndarray, int]:
        """One sample: position (3,) mm, velocity (3,) mm/s and the button mask."""
        pos, vel, buttons = np.empty(3), np.empty(3), c_int32()
        self._call("otf_haptic_read", _arrays.dptr(pos), _arrays.dptr(vel), 1,
                   ctypes.byref(buttons), outputs=4)
        return pos, vel, buttons.value

    def set_force(self, force_xyz_N: Any) -> np.ndarray:
        """Sets the force, saturated at the device's maximum; returns the force sent."""
        f = _arrays.vec3("force_xyz_N", force_xyz_N)
        sent = np.empty(3)
        self._call("otf_haptic_set_force", _arrays.dptr(sent), 1, _arrays.dptr(f), outputs=2)
        return sent

    @property
    def limits(self) -> Dict[str, float]:
        """The device's limits: max_force_N (N), damping_N_s_per_mm (the largest stable
        damping, N s/mm) and stiffness_N_per_mm (N/mm)."""
        v = [c_double() for _ in range(3)]
        self._call("otf_haptic_limits", *[ctypes.byref(x) for x in v], outputs=3)
        return dict(zip(("max_force_N", "damping_N_s_per_mm", "stiffness_N_per_mm"),
                        (x.value for x in v)))


class Camera(_Device):
    """A camera or a recording, frames as grey images at the source's depth (grab_frame)
    or as 8 bits (grab) (otforce/camera.h)."""

    _kind, _options = "camera", CameraOptions

    @property
    def frame_size(self) -> Tuple[int, int]:
        """(width, height) in pixels."""
        w, h = c_int32(), c_int32()
        self._call("otf_camera_frame_size", ctypes.byref(w), ctypes.byref(h), outputs=2)
        return w.value, h.value

    def grab(self) -> Tuple[np.ndarray, float]:
        """The next frame as a (height, width) uint8 array, and its time (s). A recording
        with no more frames raises OtfError with E_END_OF_STREAM."""
        w, h = self.frame_size
        out = np.empty((h, w), dtype=np.uint8)
        t = c_double()
        self._call("otf_camera_grab", out.ctypes.data_as(POINTER(c_uint8)), out.size,
                   ctypes.byref(t), outputs=3)
        return out, t.value

    @property
    def pixel_format(self) -> int:
        """8 or 16: the source's own depth (otf_pixel_format), at which grab_frame passes
        the values unchanged."""
        f = c_int32()
        self._call("otf_camera_pixel_format", ctypes.byref(f), outputs=1)
        return f.value

    def grab_frame(self, bits: Optional[int] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """The next frame as a (height, width) uint16 (bits=16) or uint8 (bits=8) array, at
        the source's own depth by default, and what is known about it: exposure_time_s (the
        middle of the exposure, on CLOCK_MONOTONIC), timing (CameraTiming: how that was
        found), exposure_s, source_time_s, index, dropped, origin_x_px, origin_y_px
        (camera.h)."""
        if bits is None:
            bits = self.pixel_format
        if bits not in (8, 16):
            raise ValueError(f"bits must be 8 or 16, not {bits!r}")
        w, h = self.frame_size
        out = np.empty((h, w), dtype=np.uint16 if bits == 16 else np.uint8)
        info = result(CameraFrame)
        fmt = PixelFormat.GRAY16 if bits == 16 else PixelFormat.GRAY8
        self._call("otf_camera_grab_frame", out.ctypes.data_as(c_void_p), out.nbytes, int(fmt),
                   ctypes.byref(info), outputs=4)
        meta = {f: getattr(info, f) for f, _ in CameraFrame._fields_ if f != "struct_size"}
        meta["timing"] = CameraTiming(info.timing)
        return out, meta


_functions_detector_name = lib.otf_detector_channel_name_copy


class Detector(_Device):
    """A position detector: a quadrant photodiode (or any analog detector) through a DAQ
    card (comedi:), the simulated rig's (sim:) or a recorded trace (replay:), in volts per
    channel; or a camera's region of interest around the beam (roi+CAMERA), in um of the
    bead's offset (see unit) (otforce/detector.h). read() never waits for a live device."""

    _kind, _options = "detector", DetectorOptions

    @property
    def channels(self) -> List[str]:
        """The channels' names, in the order read() returns them."""
        count = c_int32()
        self._call("otf_detector_channel_count", ctypes.byref(count), outputs=1)
        names = []
        for c in range(count.value):
            copy = _functions_detector_name
            n = copy(None, 0, self.ptr, c)
            if n < 0:
                check(n, "otf_detector_channel_name_copy", self)
            buf = ctypes.create_string_buffer(n + 1)
            copy(buf, n + 1, self.ptr, c)
            names.append(buf.value.decode("utf-8", "replace"))
        return names

    @property
    def unit(self) -> DetectorUnit:
        """VOLTS, or UM for a camera's region of interest (roi+CAMERA), whose values are the
        bead's offset from the beam in um."""
        unit = c_int32()
        self._call("otf_detector_unit", ctypes.byref(unit), outputs=1)
        return DetectorUnit(unit.value)

    def channel_range(self, channel: int) -> Tuple[float, float]:
        """(min, max) volts of a channel: the converter's range, the simulated one or a
        recording's extremes; um for roi+."""
        lo, hi = c_double(), c_double()
        self._call("otf_detector_channel_range", ctypes.byref(lo), ctypes.byref(hi), int(channel), outputs=2)
        return lo.value, hi.value

    def read(self) -> Tuple[np.ndarray, Dict[str, Any]]:
        """The newest sample: volts (one per channel) and time_s (CLOCK_MONOTONIC), index,
        skipped (samples the reads missed since open) and saturated (bit c: channel c at
        an end of its range). A recording with no more rows raises OtfError with
        E_END_OF_STREAM."""
        volts = np.empty(int(DetectorLimit.MAX_CHANNELS))
        info = result(DetectorSample)
        self._call("otf_detector_read", _arrays.dptr(volts), volts.size, ctypes.byref(info), outputs=3)
        meta = {f: getattr(info, f) for f, _ in DetectorSample._fields_
                if f not in ("struct_size", "channel_count", "reserved0")}
        return volts[:info.channel_count].copy(), meta


def detector_offset_um(volts: Any, rd_um_per_V: Any, zero_V: Any = None) -> np.ndarray:
    """The bead's offset (um) from detector volts: Rd (V - V0) per channel, with Rd the
    displacement sensitivity of a calibration (one per channel; its sign is the axis's
    direction) and V0 (zero_V, default 0) the volts with the bead at the trap centre
    (otf_detector_offset_um; physics.md section 6)."""
    v = _arrays.vector("volts", volts)
    rd = np.broadcast_to(np.asarray(rd_um_per_V, dtype=float), v.shape).copy()
    zero = None if zero_V is None else np.broadcast_to(np.asarray(zero_V, dtype=float), v.shape).copy()
    out = np.empty(v.size)
    call("otf_detector_offset_um", _arrays.dptr(out), out.size, _arrays.dptr(v),
         None if zero is None else _arrays.dptr(zero), _arrays.dptr(rd), v.size, thread_copy=_thread_copy)
    return out


class SimWorld(Handle):
    """The simulated rig behind the sim: devices (otforce/sim.h). SimWorld(name, ...) makes
    a world (with the spheres of specimen_file, else those the specimen option names);
    sim: devices opened with ?world=name afterwards share it. SimWorld.find(name)
    takes a handle on a world the devices made. clock=SimClock.MANUAL stands the world still
    until advance() (or a camera grab) moves it. Other keyword options are those of
    otf_sim_world_options (beam_camera_um, stage_start_um, seed, temperature_c, ...)."""

    _kind = "sim_world"

    def __init__(self, name: str = "default", specimen_file: Optional[str] = None, **opts: Any) -> None:
        o = options(SimWorldOptions, "otf_sim_world_options_init",
                    {k: int(v) if k in ("clock", "specimen") else v for k, v in opts.items()})
        self._create("otf_sim_world_new", name.encode("utf-8"),
                     None if specimen_file is None else str(specimen_file).encode("utf-8"), ctypes.byref(o))
        self.name = name

    @classmethod
    def find(cls, name: str = "default") -> "SimWorld":
        world = cls.__new__(cls)
        world._create("otf_sim_world_find", name.encode("utf-8"))
        world.name = name
        return world

    @staticmethod
    def name_of(uri: str) -> str:
        """The world a sim: device URI names."""
        n = lib.otf_sim_world_name(None, 0, uri.encode("utf-8"))
        if n < 0:
            call("otf_sim_world_name", None, 0, uri.encode("utf-8"), thread_copy=_thread_copy)
        buf = ctypes.create_string_buffer(n + 1)
        lib.otf_sim_world_name(buf, n + 1, uri.encode("utf-8"))
        return buf.value.decode("utf-8")

    def add_sphere(self, sphere_id: int, anchor: bool, centre_xyz_um: Any, radius_um: float) -> None:
        """Adds an anchor (anchor=True, fixed to the glass) or a mobile sphere at a centre in
        sample um, at least its radius above the glass; ids are new and from 1."""
        c = _arrays.vec3("centre_xyz_um", centre_xyz_um)
        kind = SphereKind.ANCHOR if anchor else SphereKind.MOBILE
        self._call("otf_sim_world_add_sphere", int(sphere_id), int(kind), _arrays.dptr(c), float(radius_um))

    def place_sphere(self, sphere_id: int, centre_xyz_um: Any) -> None:
        """Puts a free mobile sphere at a centre in sample um (a trapped one is let go)."""
        c = _arrays.vec3("centre_xyz_um", centre_xyz_um)
        self._call("otf_sim_world_place_sphere", int(sphere_id), _arrays.dptr(c))

    def trap(self) -> int:
        """The laser filter off: traps the free sphere under the beam; its id, or 0."""
        out = c_int32()
        self._call("otf_sim_world_trap", ctypes.byref(out), outputs=1)
        return out.value

    def release(self) -> None:
        """The laser filter on: the trapped bead, if any, is let go where it is."""
        self._call("otf_sim_world_release")

    def set_goal(self, goal_xyz_um: Any) -> None:
        """Where the simulated operator wants the trapped sphere (sample um)."""
        g = _arrays.vec3("goal_xyz_um", goal_xyz_um)
        self._call("otf_sim_world_set_goal", _arrays.dptr(g))

    def show(self, screen: int) -> None:
        """What the screen shows the operator: a SimScreen mask."""
        self._call("otf_sim_world_show", int(SimScreen(screen)))

    def advance(self, dt_s: float) -> None:
        """Moves a manual-clock world on by dt_s (0 < dt_s <= 60)."""
        self._call("otf_sim_world_advance", float(dt_s))

    @property
    def time_s(self) -> float:
        """The world's time: CLOCK_MONOTONIC s, or s since creation on a manual clock."""
        out = c_double()
        self._call("otf_sim_world_time", ctypes.byref(out), outputs=1)
        return out.value

    def bead(self) -> Tuple[int, Optional[np.ndarray]]:
        """The trapped bead's id and true centre (sample um); (0, None) with none trapped."""
        out, bead_id = np.empty(3), c_int32()
        self._call("otf_sim_world_bead", _arrays.dptr(out), 1, ctypes.byref(bead_id), outputs=3)
        return bead_id.value, (out if bead_id.value else None)

    def sphere(self, sphere_id: int) -> Tuple[np.ndarray, int]:
        """A sphere's true centre (sample um) and the anchor it bound to (0: none)."""
        out, bound = np.empty(3), c_int32()
        self._call("otf_sim_world_sphere", _arrays.dptr(out), 1, ctypes.byref(bound), int(sphere_id), outputs=3)
        return out, bound.value

    @property
    def stage_um(self) -> np.ndarray:
        """The stage's true position (um)."""
        out = np.empty(3)
        self._call("otf_sim_world_stage", _arrays.dptr(out), 1, outputs=2)
        return out

    def events(self, capacity: int = 64) -> List[Dict[str, Any]]:
        """Takes the queued events, oldest first: dicts of kind (SimEventKind), sphere_id,
        anchor_id, time_s and position_um."""
        buf = (SimEvent * capacity)()
        for e in buf:
            e.struct_size = ctypes.sizeof(SimEvent)
        count, dropped = c_size_t(), c_uint64()
        self._call("otf_sim_world_events", buf, capacity, ctypes.byref(count), ctypes.byref(dropped),
                   ctypes.sizeof(SimEvent), outputs=4)
        return [{"kind": SimEventKind(e.kind), "sphere_id": e.sphere_id, "anchor_id": e.anchor_id,
                 "time_s": e.time_s, "position_um": np.array(e.position_um)} for e in buf[:count.value]]


for _cls, _ptr in ((Stage, StagePtr), (Haptic, HapticPtr), (Camera, CameraPtr), (Detector, DetectorPtr),
                   (SimWorld, SimWorldPtr)):
    _cls.declare_handle(_ptr, lib, _thread_copy)
