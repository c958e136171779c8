"""Spheres from camera frames (otforce/vision.h; physics.md sections 1 and 9): detection with
sub-pixel refinement, anchor/mobile classification, tracking over frames, and the synthetic
camera. Frames are 2-D NumPy arrays of uint8 or uint16 (any strides; copied where the rows
are not contiguous); the centre of the top-left pixel is (0, 0). A Vision or Tracker serves one thread at a time."""
from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, c_double, c_int, c_int32, c_size_t, c_uint32, c_uint64, c_void_p
from typing import Any, List, Sequence

import numpy as np

from . import _arrays
from ._library import Handle, call, declare_all, opaque, options, options_dict, result, result_tuple
from .enums import ImageModel, PixelFormat, SphereFlag, SphereKind


class VisionOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("threshold_policy", c_int32), ("pixel_size_um", c_double),
                ("min_radius_px", c_double), ("max_radius_px", c_double), ("threshold", c_double),
                ("classify_channel", c_int32), ("reserved0", c_int32), ("class_contrast", c_double),
                ("contrast", c_int32), ("refine", c_int32)]


class VisionRoi(Structure):
    _fields_ = [("struct_size", c_uint32), ("x", c_int32), ("y", c_int32), ("width", c_int32),
                ("height", c_int32), ("single_sphere", c_int32), ("reserved0", c_int32)]


class SphereStruct(Structure):
    _fields_ = [("struct_size", c_uint32), ("id", c_int32), ("kind", c_int32), ("neighbours", c_int32),
                ("x_px", c_double), ("y_px", c_double), ("radius_px", c_double), ("x_um", c_double),
                ("y_um", c_double), ("radius_um", c_double), ("amplitude", c_double), ("intensity", c_double),
                ("background", c_double), ("psf_sigma_px", c_double), ("sigma_px", c_double),
                ("sigma_radius_px", c_double), ("model", c_int32), ("flags", c_int32), ("quality", c_double)]


class RenderOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("pixel_format", c_int32), ("snr", c_double),
                ("background_e", c_double), ("read_noise_e", c_double), ("gain_adu_per_e", c_double),
                ("psf_sigma_px", c_double), ("anchor_brightness", c_double), ("seed", c_uint64),
                ("noise", c_int32), ("reserved0", c_int32), ("model", c_int32), ("reserved1", c_int32),
                ("ring_width_px", c_double), ("ring_ratio", c_double)]


class TrackerOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("max_missed_frames", c_int32), ("max_step_px", c_double),
                ("trap_capture_px", c_double)]


class TrackStruct(Structure):
    _fields_ = [("struct_size", c_uint32), ("id", c_int32), ("kind", c_int32), ("trapped", c_int32),
                ("frames_seen", c_int32), ("frames_missed", c_int32), ("detection", c_int32),
                ("reserved0", c_int32), ("x_px", c_double), ("y_px", c_double), ("radius_px", c_double),
                ("vx_px_per_frame", c_double), ("vy_px_per_frame", c_double)]


Sphere = result_tuple("Sphere", SphereStruct, """\
One detected sphere (otf_sphere; physics.md section 9). Pixel coordinates have the centre
of the top-left pixel at (0, 0); um coordinates are pixels times pixel_size_um.""", {
    "id": "1, 2, ... in the order of the frame's rows (ignored by render)",
    "kind": "SphereKind: ANCHOR, MOBILE or UNKNOWN (classification)",
    "neighbours": "spheres fitted jointly with this one (touching or close)",
    "x_px": "centre x, px", "y_px": "centre y, px",
    "radius_px": "radius of the disc before blurring, px",
    "x_um": "centre x, um", "y_um": "centre y, um", "radius_um": "radius, um",
    "amplitude": "plateau height above the background, pixel values",
    "intensity": "background-subtracted integral amplitude * pi * radius_px^2, pixel values",
    "background": "local background, pixel values",
    "psf_sigma_px": "fitted blur (Gaussian sigma), px",
    "sigma_px": "standard error of each centre coordinate, px; NaN (flag NO_SIGMA) when the fit gives none",
    "sigma_radius_px": "standard error of radius_px, px; NaN (flag NO_SIGMA) when there is none",
    "model": "ImageModel fitted: BRIGHT_DISC, DARK_DISC, DARK_RING, BRIGHT_RING or DOME",
    "flags": "SphereFlag bits: NO_SIGMA (no standard error), AT_EDGE (cut by the frame), NO_FIT (a ring, traced)",
    "quality": "0 to 1: R^2 of the model over the sphere's pixels (a ring: the share of rays on its circle)",
}, enums={"kind": SphereKind, "model": ImageModel, "flags": SphereFlag})
Track = result_tuple("Track", TrackStruct, """\
One tracked sphere over frames (otf_track).""", {
    "id": "stable id: 1, 2, ... in order of first sight, never reused",
    "kind": "SphereKind seen most often",
    "trapped": "True for the sphere held by the beam",
    "frames_seen": "frames with a detection",
    "frames_missed": "consecutive frames without a detection, up to now",
    "detection": "index of this frame's detection in the update's list, or -1",
    "reserved0": "reserved, 0",
    "x_px": "last position x (predicted while missed; the beam's if trapped), px",
    "y_px": "last position y, px",
    "radius_px": "radius, px",
    "vx_px_per_frame": "velocity x, px per frame", "vy_px_per_frame": "velocity y, px per frame",
}, enums={"kind": SphereKind})

VisionPtr = opaque("otf_vision")
TrackerPtr = opaque("otf_tracker")
_S = POINTER(SphereStruct)
declare_all([
    ("otf_vision_options_init", c_int, [POINTER(VisionOptions), c_uint32]),
    ("otf_vision_new", c_int, [POINTER(VisionPtr), POINTER(VisionOptions)]),
    ("otf_vision_get_options", c_int, [POINTER(VisionOptions), VisionPtr]),
    ("otf_vision_detect", c_int, [POINTER(c_size_t), VisionPtr, c_void_p, c_int32, c_int32, c_size_t, c_int32]),
    ("otf_vision_roi_init", c_int, [POINTER(VisionRoi), c_uint32]),
    ("otf_vision_detect_roi", c_int, [POINTER(c_size_t), VisionPtr, c_void_p, c_int32, c_int32, c_size_t, c_int32,
                                      POINTER(VisionRoi)]),
    ("otf_vision_classify", c_int, [VisionPtr, c_void_p, c_int32, c_int32, c_size_t, c_int32]),
    ("otf_vision_spheres", c_int, [_S, c_size_t, VisionPtr, c_uint32]),
    ("otf_render_options_init", c_int, [POINTER(RenderOptions), c_uint32]),
    ("otf_vision_render", c_int, [c_void_p, c_size_t, c_int32, c_int32, c_size_t, POINTER(RenderOptions), _S,
                                  c_size_t, c_uint32]),
    ("otf_tracker_options_init", c_int, [POINTER(TrackerOptions), c_uint32]),
    ("otf_tracker_new", c_int, [POINTER(TrackerPtr), POINTER(TrackerOptions)]),
    ("otf_tracker_update", c_int, [POINTER(c_size_t), TrackerPtr, _S, c_size_t, c_uint32, c_int32, c_double,
                                   c_double]),
    ("otf_tracker_tracks", c_int, [POINTER(TrackStruct), c_size_t, TrackerPtr, c_uint32]),
    ("otf_tracker_trapped_id", c_int, [POINTER(c_int32), TrackerPtr]),
])


def _frame(name: str, value: Any) -> tuple:
    """A frame as the C call reads it: the array (a copy if its rows were not contiguous
    or not in native byte order), its format and its row stride in bytes."""
    pixels = _arrays.image(name, value, (np.uint8, np.uint16))
    formats = {np.dtype(np.uint8): PixelFormat.GRAY8, np.dtype(np.uint16): PixelFormat.GRAY16}
    return pixels, formats[pixels.dtype], pixels.strides[0]


def _spheres_in(spheres: Sequence[Any]) -> Any:
    """Spheres to render or track: Sphere tuples, or (x_px, y_px, radius_px[, kind]) rows."""
    array = (SphereStruct * max(1, len(spheres)))()
    for i, s in enumerate(spheres):
        a = array[i]
        a.struct_size = ctypes.sizeof(SphereStruct)
        if isinstance(s, Sphere):
            for f, _ in SphereStruct._fields_[1:]:
                setattr(a, f, getattr(s, f))
            continue
        row = list(s)
        if len(row) not in (3, 4):
            raise ValueError(f"sphere {i} must be (x_px, y_px, radius_px[, kind]), not {s!r}")
        a.x_px, a.y_px, a.radius_px = (float(v) for v in row[:3])
        a.kind = int(row[3]) if len(row) == 4 else 0
    return array


class Vision(Handle):
    """Vision(pixel_size_um=0.2, min_radius_px=2, max_radius_px=40, contrast=0, ...): the
    keywords are the fields of otf_vision_options (contrast: 0 auto, 1 bright, 2 dark,
    3 ring; refine: Refine.PROFILE, the default fit, or Refine.RADIAL, no fit). Each Sphere carries its model (otf_image_model), flags (otf_sphere_flag:
    1 no standard error, NaN sigmas; 2 cut by the frame's edge; 4 not fitted) and quality."""

    _kind = "vision"

    def __init__(self, **opts: Any) -> None:
        self._create("otf_vision_new", ctypes.byref(options(VisionOptions, "otf_vision_options_init", opts)))

    @property
    def options(self) -> dict:
        """The options the detector was made with, as a dict (the fields of
        otf_vision_options)."""
        o = result(VisionOptions)
        self._call("otf_vision_get_options", ctypes.byref(o), outputs=1)
        return options_dict(o)

    def detect(self, frame: Any) -> List[Sphere]:
        """The spheres of one frame, sorted by id."""
        pixels, fmt, stride = _frame("frame", frame)
        count = c_size_t()
        self._call("otf_vision_detect", ctypes.byref(count), pixels.ctypes.data_as(c_void_p),
                   pixels.shape[1], pixels.shape[0], stride, int(fmt), outputs=1)
        return self._spheres(count.value)

    def detect_roi(self, frame: Any, **roi: Any) -> List[Sphere]:
        """The spheres of a region of the frame, in the frame's coordinates; the keywords
        are the fields of otf_vision_roi (x, y, width, height; single_sphere=1 follows the
        region's one sphere from call to call)."""
        pixels, fmt, stride = _frame("frame", frame)
        region = options(VisionRoi, "otf_vision_roi_init", roi)
        count = c_size_t()
        self._call("otf_vision_detect_roi", ctypes.byref(count), pixels.ctypes.data_as(c_void_p),
                   pixels.shape[1], pixels.shape[0], stride, int(fmt), ctypes.byref(region), outputs=1)
        return self._spheres(count.value)

    def _spheres(self, count: int) -> List[Sphere]:
        if count == 0:
            return []
        array = (SphereStruct * count)()
        for a in array:
            a.struct_size = ctypes.sizeof(SphereStruct)
        self._call("otf_vision_spheres", array, count, ctypes.sizeof(SphereStruct), outputs=2)
        return [Sphere.of(a) for a in array]

    def classify(self, fluorescence: Any) -> None:
        """Reclassifies the last detection from a fluorescence frame of the same size."""
        pixels, fmt, stride = _frame("fluorescence", fluorescence)
        self._call("otf_vision_classify", pixels.ctypes.data_as(c_void_p), pixels.shape[1], pixels.shape[0],
                   stride, int(fmt))


def render(spheres: Sequence[Any], width: int, height: int, **opts: Any) -> np.ndarray:
    """The synthetic camera: a (height, width) frame of the spheres, uint16 unless
    pixel_format=PixelFormat.GRAY8; the keywords are the fields of otf_render_options."""
    o = options(RenderOptions, "otf_render_options_init", opts)
    dtype = np.uint8 if o.pixel_format == PixelFormat.GRAY8 else np.uint16
    out = np.zeros((int(height), int(width)), dtype=dtype)
    array = _spheres_in(spheres)
    call("otf_vision_render", out.ctypes.data_as(c_void_p), out.nbytes, int(width), int(height), out.strides[0],
         ctypes.byref(o), array, len(spheres), ctypes.sizeof(SphereStruct))
    return out


class Tracker(Handle):
    """Tracker(max_missed_frames=5, max_step_px=6, trap_capture_px=3): links detections
    over frames into tracks with stable ids, one frame at a time."""

    _kind = "tracker"

    def __init__(self, **opts: Any) -> None:
        self._create("otf_tracker_new", ctypes.byref(options(TrackerOptions, "otf_tracker_options_init", opts)))

    def update(self, spheres: Sequence[Any], beam_px: Any = None) -> List[Track]:
        """Adds one frame's detections; beam_px = (x, y) while the trap is on. Returns the
        live tracks, sorted by id."""
        array = _spheres_in(spheres)
        count = c_size_t()
        beam = (0.0, 0.0) if beam_px is None else tuple(float(v) for v in beam_px)
        if len(beam) != 2:
            raise ValueError("beam_px must be (x, y)")
        self._call("otf_tracker_update", ctypes.byref(count), array, len(spheres), ctypes.sizeof(SphereStruct),
                   0 if beam_px is None else 1, beam[0], beam[1], outputs=1)
        if count.value == 0:
            return []
        tracks = (TrackStruct * count.value)()
        for t in tracks:
            t.struct_size = ctypes.sizeof(TrackStruct)
        self._call("otf_tracker_tracks", tracks, count.value, ctypes.sizeof(TrackStruct), outputs=2)
        return [Track.of(t) for t in tracks]

    @property
    def trapped_id(self) -> int:
        """The trapped sphere's track id, or 0 when none is trapped."""
        out = c_int32()
        self._call("otf_tracker_trapped_id", ctypes.byref(out), outputs=1)
        return out.value


Vision.declare_handle(VisionPtr)
Tracker.declare_handle(TrackerPtr)
