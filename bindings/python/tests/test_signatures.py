"""The binding's ctypes signatures, structs and enums against the public headers, read by
tests/abi/cheader.py: a change to the C ABI that the binding does not follow fails here."""
import ctypes
import os

import pytest

import cheader
import otforce
from otforce import _library
from otforce.enums import C_DRIVER_ENUMS, C_ENUMS
from otforce import calibration, drivers, frames, guidance, learning, metrics, scene, session, teleop, trap, vision

INCLUDE = os.environ.get("OTFORCE_INCLUDE", "")
GENERATED = os.environ.get("OTFORCE_GENERATED_INCLUDE", "")
DRIVERS_INCLUDE = os.environ.get("OTFORCE_DRIVERS_INCLUDE", "")

SCALARS = {"int": ctypes.c_int, "double": ctypes.c_double, "size_t": ctypes.c_size_t,
           "int32_t": ctypes.c_int32, "uint32_t": ctypes.c_uint32, "uint64_t": ctypes.c_uint64,
           "uint8_t": ctypes.c_uint8}
STRUCTS = {"otf_frames_options": frames.FramesOptions, "otf_scene_options": scene.SceneOptions,
           "otf_guidance_options": guidance.GuidanceOptions,
           "otf_guidance_forces": guidance.GuidanceForces,
           "otf_governor_options": guidance.GovernorOptions,
           "otf_plan_options": guidance.PlanOptions, "otf_plan_result": guidance.PlanResult,
           "otf_trap_options": trap.TrapOptions,
           "otf_learning_fit": learning.LearningFitStruct,
           "otf_escape_options": calibration.EscapeOptions,
           "otf_escape_result": calibration.EscapeResultStruct,
           "otf_height_fit": calibration.HeightFitStruct,
           "otf_psd_options": calibration.PsdOptions,
           "otf_psd_result": calibration.PsdResultStruct,
           "otf_psd_drive": calibration.PsdDrive,
           "otf_learning_options": learning.LearningOptions,
           "otf_trial_metrics": metrics.TrialMetricsStruct,
           "otf_teleop_options": teleop.TeleopOptions, "otf_teleop_input": teleop.TeleopInput,
           "otf_teleop_output": teleop.TeleopOutput,
           "otf_stage_options": drivers.StageOptions, "otf_haptic_options": drivers.HapticOptions,
           "otf_camera_options": drivers.CameraOptions,
           "otf_detector_options": drivers.DetectorOptions, "otf_detector_sample": drivers.DetectorSample,
           "otf_stage_stream_status": drivers.StageStreamStatus, "otf_camera_frame": drivers.CameraFrame,
           "otf_sim_world_options": drivers.SimWorldOptions, "otf_sim_event": drivers.SimEvent,
           "otf_vision_options": vision.VisionOptions, "otf_sphere": vision.SphereStruct,
           "otf_render_options": vision.RenderOptions, "otf_tracker_options": vision.TrackerOptions,
           "otf_track": vision.TrackStruct, "otf_vision_roi": vision.VisionRoi,
           "otf_session_options": session.SessionOptions, "otf_session_input": session.SessionInput,
           "otf_session_output": session.SessionOutput, "otf_session_event": session.SessionEventStruct,
           "otf_session_summary": session.SessionSummaryStruct}
HANDLES = {"otf_frames": frames.FramesPtr, "otf_scene": scene.ScenePtr,
           "otf_guidance": guidance.GuidancePtr, "otf_governor": guidance.GovernorPtr,
           "otf_trap": trap.TrapPtr, "otf_teleop": teleop.TeleopPtr,
           "otf_stage": drivers.StagePtr, "otf_haptic": drivers.HapticPtr,
           "otf_camera": drivers.CameraPtr, "otf_sim_world": drivers.SimWorldPtr,
           "otf_detector": drivers.DetectorPtr,
           "otf_vision": vision.VisionPtr,
           "otf_tracker": vision.TrackerPtr, "otf_session": session.SessionPtr}


@pytest.fixture(scope="module")
def header():
    if not INCLUDE:
        pytest.fail("OTFORCE_INCLUDE must name libotforce/include (ctest sets it)")
    return cheader.parse(INCLUDE, generated_dir=GENERATED or None)


@pytest.fixture(scope="module")
def drivers_header():
    """The drivers' headers alone (less the libotforce headers they include)."""
    if not DRIVERS_INCLUDE:
        pytest.fail("OTFORCE_DRIVERS_INCLUDE must name drivers/include (ctest sets it)")
    return cheader.parse(DRIVERS_INCLUDE, umbrella="otforce/drivers.h",
                         generated_dir=GENERATED or None, extra_dirs=[INCLUDE])


def expected_ctype(p):
    """The ctypes type a header parameter must be declared with."""
    base = p.base
    stars = p.type.count("*") + (1 if p.array_len else 0)
    if base == "char" and stars == 1:
        return ctypes.c_char_p
    if base == "void" and stars == 1:
        return ctypes.c_void_p  # a frame's pixels, 8 or 16 bits
    if base in HANDLES:
        t = HANDLES[base]
        return ctypes.POINTER(t) if stars == 2 else t
    t = STRUCTS.get(base) or SCALARS[base]
    for _ in range(stars):
        t = ctypes.POINTER(t)
    return t


@pytest.mark.parametrize("table,which", [(_library.declared, "header"),
                                         (_library.declared_drivers, "drivers_header")])
def test_every_declared_function_matches_the_header(table, which, request):
    assert len(table) > 20
    functions = request.getfixturevalue(which).functions
    for name, (restype, argtypes) in table.items():
        fn = functions[name]
        want_ret = None if fn.returns == "void" else (
            ctypes.c_char_p if fn.returns == "const char *" else SCALARS[fn.returns])
        assert restype == want_ret, name
        assert argtypes == [expected_ctype(p) for p in fn.params], name


# Not bound: the thread-local message getter (the binding reads the copies instead), the
# version pair (declared at load time, before the table) and the flat companions that
# exist for callers without structs (bindings/labview); Python binds the struct forms.
UNBOUND = {"otf_last_error", "otf_version", "otf_version_string", "otf_guidance_evaluate_flat",
           "otf_teleop_tick_flat", "otf_teleop_new_flat", "otf_session_new_flat",
           "otf_session_frame_gray8", "otf_session_frame_gray16", "otf_session_detections_flat",
           "otf_session_tick_flat", "otf_session_events_flat", "otf_session_get_summary_flat",
           "otf_session_get_feedback_flat"}
UNBOUND_ENUMS = {"otf_guidance_flat", "otf_teleop_flat", "otf_session_flat", "otf_session_summary_flat",
                 "otf_session_feedback_flat"}
UNBOUND_DRIVERS = {"otf_stage_stream_status_flat", "otf_camera_grab_frame_gray8", "otf_camera_grab_frame_gray16",
                   "otf_detector_read_flat"}
UNBOUND_DRIVER_ENUMS = {"otf_stage_status_flat", "otf_camera_frame_flat", "otf_detector_sample_flat"}


def test_every_header_function_is_bound(header, drivers_header):
    assert set(header.functions) - set(_library.declared) == UNBOUND
    own = set(drivers_header.functions) - set(header.functions)
    # The thread message pointer: the binding reads the copy instead.
    assert own - set(_library.declared_drivers) == {"otf_drivers_last_error"} | UNBOUND_DRIVERS


def test_structs_match_the_header(header, drivers_header):
    for cname, py in STRUCTS.items():
        fields = (header.structs.get(cname) or drivers_header.structs[cname])
        assert [f for f, _ in py._fields_] == [f.name for f in fields], cname
        for (fname, ftype), f in zip(py._fields_, fields):
            t = SCALARS[f.base]
            assert ftype == (t * f.array_len if f.array_len else t), (cname, fname)


def test_enums_match_the_header(header, drivers_header):
    assert set(C_ENUMS) == set(header.enums) - UNBOUND_ENUMS
    assert set(C_DRIVER_ENUMS) == set(drivers_header.enums) - set(header.enums) - UNBOUND_DRIVER_ENUMS
    for table, h in ((C_ENUMS, header), (C_DRIVER_ENUMS, drivers_header)):
        for cname, (py, prefix) in table.items():
            assert {prefix + m.name: m.value for m in py} == h.enums[cname], cname


def test_version_check():
    assert otforce.library_version()[:2] == (0, 1)
    _library.check_version("0.1.7")
    with pytest.raises(otforce.VersionMismatchError, match="needs libotforce 0.2.x"):
        _library.check_version("0.2.0")


def test_package_version_is_the_projects():
    """pyproject.toml, the package and the C headers carry one version."""
    import re
    import pathlib
    version_h = pathlib.Path(GENERATED, "otforce", "version.h").read_text()
    c_version = re.search(r'OTF_VERSION_STRING\s+"([^"]+)"', version_h).group(1)
    pyproject = (pathlib.Path(__file__).parents[1] / "pyproject.toml").read_text()
    assert otforce.__version__ == c_version
    assert f'version = "{c_version}"' in pyproject
