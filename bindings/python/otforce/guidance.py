"""The guidance forces, the stage speed governor and the planner (otforce/guidance.h,
governor.h, planner.h; physics.md sections 3-5). One Guidance or Governor handle per thread."""
from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, c_double, c_int, c_int32, c_size_t, c_uint32
from dataclasses import dataclass
from typing import Any, Tuple

import numpy as np

from . import _arrays
from ._arrays import c_double_p as _D
from ._library import Handle, declare_all, opaque, options, options_dict
from .enums import GovernorFlag, GuidanceFlag, PlanOutcome
from .frames import Frames, FramesPtr
from .scene import Scene, ScenePtr, grow

_V3 = c_double * 3


class GuidanceOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("goal_kernel", c_int32),
                ("obstacle_kernel", c_int32), ("alpha_N_per_mm", c_double),
                ("beta_mm2_per_N", c_double), ("influence_factor", c_double),
                ("firas_eta_N_mm3", c_double), ("fixture_stiffness_N_per_mm", c_double),
                ("fixture_activation_factor", c_double), ("damping_N_s_per_mm", c_double),
                ("device_max_damping_N_s_per_mm", c_double), ("force_max_N", c_double),
                ("ramp_in_s", c_double)]


class GuidanceForces(Structure):
    _fields_ = [("struct_size", c_uint32), ("flags", c_uint32), ("total_N", _V3),
                ("field_N", _V3), ("fixture_N", _V3), ("drag_N", _V3),
                ("potential_N_mm", c_double), ("ramp", c_double), ("unsaturated_N", c_double)]


class GovernorOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("max_speed_um_s", c_double),
                ("travel_min_um", _V3), ("travel_max_um", _V3), ("max_dt_s", c_double)]


class PlanOptions(Structure):
    _fields_ = [("struct_size", c_uint32), ("fallback", c_int32), ("max_step_um", c_double),
                ("min_step_um", c_double), ("goal_tolerance_um", c_double),
                ("vertex_spacing_um", c_double), ("max_iterations", c_uint32),
                ("astar_cell_um", c_double)]


class PlanResult(Structure):
    _fields_ = [("struct_size", c_uint32), ("outcome", c_int32), ("vertex_count", c_uint32),
                ("iterations", c_uint32), ("length_um", c_double), ("end_um", _V3)]


GuidancePtr = opaque("otf_guidance")
GovernorPtr = opaque("otf_governor")
declare_all([
    ("otf_guidance_options_init", c_int, [POINTER(GuidanceOptions), c_uint32]),
    ("otf_guidance_new", c_int,
     [POINTER(GuidancePtr), ScenePtr, FramesPtr, POINTER(GuidanceOptions)]),
    ("otf_guidance_get_options", c_int, [POINTER(GuidanceOptions), GuidancePtr]),
    ("otf_guidance_engage", c_int, [GuidancePtr, c_double]),
    ("otf_guidance_disengage", c_int, [GuidancePtr]),
    ("otf_guidance_evaluate", c_int, [POINTER(GuidanceForces), GuidancePtr, _D, _D, c_double]),
    ("otf_guidance_field", c_int, [_D, _D, GuidancePtr, _D]),
    ("otf_guidance_damping", c_int, [_D, GuidancePtr]),
    ("otf_governor_options_init", c_int, [POINTER(GovernorOptions), c_uint32]),
    ("otf_governor_new", c_int, [POINTER(GovernorPtr), _D, POINTER(GovernorOptions)]),
    ("otf_governor_step", c_int, [_D, POINTER(c_uint32), GovernorPtr, _D, c_double]),
    ("otf_governor_reset", c_int, [GovernorPtr, _D]),
    ("otf_governor_position", c_int, [_D, GovernorPtr]),
    ("otf_plan_options_init", c_int, [POINTER(PlanOptions), c_uint32]),
    ("otf_plan_path", c_int,
     [_D, c_size_t, POINTER(PlanResult), GuidancePtr, _D, POINTER(PlanOptions)]),
])


@dataclass(frozen=True)
class Forces:
    """One haptic tick, in newtons in the haptic frame."""
    total_N: np.ndarray
    field_N: np.ndarray
    fixture_N: np.ndarray
    drag_N: np.ndarray
    potential_N_mm: float
    ramp: float
    unsaturated_N: float
    flags: GuidanceFlag


@dataclass(frozen=True)
class Plan:
    points_um: np.ndarray      # (n, 3)
    outcome: PlanOutcome
    iterations: int
    length_um: float
    end_um: np.ndarray


class Guidance(Handle):
    """Guidance(scene, frames, **options): the options are the fields of
    otf_guidance_options (alpha_N_per_mm, beta_mm2_per_N, goal_kernel, ...). The handle
    keeps what it needs of scene and frames, which may be closed first."""

    _kind = "guidance"

    def __init__(self, scene: Scene, frames: Frames, **opts: Any) -> None:
        o = options(GuidanceOptions, "otf_guidance_options_init",
                    {k: int(v) if k.endswith("_kernel") else v for k, v in opts.items()})
        self._create("otf_guidance_new", scene.ptr, frames.ptr, ctypes.byref(o))

    @property
    def options(self) -> dict:
        """The options the handle was made with, as a dict (the fields of
        otf_guidance_options)."""
        o = GuidanceOptions(struct_size=ctypes.sizeof(GuidanceOptions))
        self._call("otf_guidance_get_options", ctypes.byref(o), outputs=1)
        return options_dict(o)

    def engage(self, time_s: float) -> None:
        """Starts the force ramp-in at time_s (s, on the caller's monotonic clock);
        until then the total force is zero."""
        self._call("otf_guidance_engage", time_s)

    def disengage(self) -> None:
        """Stops the guidance: the total force is zero until the next engage."""
        self._call("otf_guidance_disengage")

    def evaluate(self, trapped_um: Any, stylus_velocity_mm_s: Any, time_s: float) -> Forces:
        """One haptic tick (otf_guidance_evaluate): the forces on the stylus for the
        trapped sphere at trapped_um (um, sample frame), the stylus moving at
        stylus_velocity_mm_s (mm/s), at time_s (s). Returns Forces in N, saturated at
        force_max_N and ramped in after engage."""
        p = _arrays.vec3("trapped_um", trapped_um)
        v = _arrays.vec3("stylus_velocity_mm_s", stylus_velocity_mm_s)
        f = GuidanceForces(struct_size=ctypes.sizeof(GuidanceForces))
        self._call("otf_guidance_evaluate", ctypes.byref(f), _arrays.dptr(p), _arrays.dptr(v),
                   time_s, outputs=1)
        return Forces(np.array(f.total_N), np.array(f.field_N), np.array(f.fixture_N),
                      np.array(f.drag_N), f.potential_N_mm, f.ramp, f.unsaturated_N,
                      GuidanceFlag(f.flags))

    def field(self, point_um: Any) -> Tuple[np.ndarray, float]:
        """The field alone: force (3,) N and potential N mm at one point."""
        p = _arrays.vec3("point_um", point_um)
        force, potential = np.empty(3), c_double()
        self._call("otf_guidance_field", _arrays.dptr(force), ctypes.byref(potential),
                   _arrays.dptr(p), outputs=2)
        return force, potential.value

    def field_map(self, points_um: Any) -> Tuple[np.ndarray, np.ndarray]:
        """The field at N points: forces (N, 3) N and potentials (N,) N mm."""
        pts = _arrays.points("points_um", points_um)
        forces, potentials = np.empty_like(pts), np.empty(len(pts))
        potential = c_double()
        for k in range(len(pts)):
            self._call("otf_guidance_field", _arrays.dptr(forces[k]), ctypes.byref(potential),
                       _arrays.dptr(pts[k]), outputs=2)
            potentials[k] = potential.value
        return forces, potentials

    def damping(self) -> float:
        """The damping actually rendered, N s/mm: min(damping, device_max_damping)."""
        out = c_double()
        self._call("otf_guidance_damping", ctypes.byref(out), outputs=1)
        return out.value

    def plan_path(self, start_um: Any, **opts: Any) -> Plan:
        """A collision-free path from start_um to the scene's goal (otforce/planner.h);
        the options are the fields of otf_plan_options."""
        s = _arrays.vec3("start_um", start_um)
        o = options(PlanOptions, "otf_plan_options_init",
                    {k: int(v) if k == "fallback" else v for k, v in opts.items()})

        def attempt(capacity: int) -> Plan:
            out = np.empty((capacity, 3))
            r = PlanResult(struct_size=ctypes.sizeof(PlanResult))
            self._call("otf_plan_path", _arrays.dptr(out), capacity, ctypes.byref(r),
                       _arrays.dptr(s), ctypes.byref(o), outputs=3)
            return Plan(out[:r.vertex_count].copy(), PlanOutcome(r.outcome), r.iterations,
                        r.length_um, np.array(r.end_um))
        return grow(attempt, 1024)


class Governor(Handle):
    """Governor(start_um, max_speed_um_s=33.92, travel_min_um=(0,0,0),
    travel_max_um=(80,80,80), max_dt_s=0.01)."""

    _kind = "governor"

    def __init__(self, start_um: Any, **opts: Any) -> None:
        s = _arrays.vec3("start_um", start_um)
        o = options(GovernorOptions, "otf_governor_options_init", opts)
        self._create("otf_governor_new", _arrays.dptr(s), ctypes.byref(o))

    def step(self, target_um: Any, dt_s: float) -> Tuple[np.ndarray, GovernorFlag]:
        """One step toward target_um (um) over dt_s (s, >= 0): the new stage command
        (3,) um, within the speed and travel limits, and the GovernorFlag bits that
        acted."""
        t = _arrays.vec3("target_um", target_um)
        out, flags = np.empty(3), c_uint32()
        self._call("otf_governor_step", _arrays.dptr(out), ctypes.byref(flags),
                   _arrays.dptr(t), dt_s, outputs=2)
        return out, GovernorFlag(flags.value)

    def reset(self, position_um: Any) -> None:
        """Sets the governor's stage position to position_um (um) without a speed
        limit, e.g. after the stage was moved by other means."""
        p = _arrays.vec3("position_um", position_um)
        self._call("otf_governor_reset", _arrays.dptr(p))

    def position(self) -> np.ndarray:
        """The last stage command (3,), um."""
        out = np.empty(3)
        self._call("otf_governor_position", _arrays.dptr(out), outputs=1)
        return out


Guidance.declare_handle(GuidancePtr)
Governor.declare_handle(GovernorPtr)
