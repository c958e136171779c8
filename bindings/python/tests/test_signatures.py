"""The binding's ctypes signatures, structs and enums against the public headers, read by
tests/abi/cheader.py: a change to the C ABI that the binding does not follow fails here."""
import ctypes
import os

import pytest

import cheader
import otforce
from otforce import _library
from otforce.enums import C_ENUMS
from otforce import frames, guidance, scene

INCLUDE = os.environ.get("OTFORCE_INCLUDE", "")
GENERATED = os.environ.get("OTFORCE_GENERATED_INCLUDE", "")

SCALARS = {"int": ctypes.c_int, "double": ctypes.c_double, "size_t": ctypes.c_size_t,
           "int32_t": ctypes.c_int32, "uint32_t": ctypes.c_uint32}
STRUCTS = {"otf_frames_options": frames.FramesOptions, "otf_scene_options": scene.SceneOptions,
           "otf_guidance_options": guidance.GuidanceOptions,
           "otf_guidance_forces": guidance.GuidanceForces,
           "otf_governor_options": guidance.GovernorOptions,
           "otf_plan_options": guidance.PlanOptions, "otf_plan_result": guidance.PlanResult}
HANDLES = {"otf_frames": frames.FramesPtr, "otf_scene": scene.ScenePtr,
           "otf_guidance": guidance.GuidancePtr, "otf_governor": guidance.GovernorPtr}


@pytest.fixture(scope="module")
def header():
    if not INCLUDE:
        pytest.fail("OTFORCE_INCLUDE must name libotforce/include (ctest sets it)")
    return cheader.parse(INCLUDE, generated_dir=GENERATED or None)


def expected_ctype(p):
    """The ctypes type a header parameter must be declared with."""
    base = p.base
    stars = p.type.count("*") + (1 if p.array_len else 0)
    if base == "char" and stars == 1:
        return ctypes.c_char_p
    if base in HANDLES:
        t = HANDLES[base]
        return ctypes.POINTER(t) if stars == 2 else t
    t = STRUCTS.get(base) or SCALARS[base]
    for _ in range(stars):
        t = ctypes.POINTER(t)
    return t


def test_every_declared_function_matches_the_header(header):
    assert len(_library.declared) > 40
    for name, (restype, argtypes) in _library.declared.items():
        fn = header.functions[name]
        want_ret = None if fn.returns == "void" else (
            ctypes.c_char_p if fn.returns == "const char *" else SCALARS[fn.returns])
        assert restype == want_ret, name
        assert argtypes == [expected_ctype(p) for p in fn.params], name


# Not bound: the thread-local message getter (the binding reads the copies instead), the
# version pair (declared at load time, before the table) and the flat companions that
# exist for callers without structs (bindings/labview); Python binds the struct forms.
UNBOUND = {"otf_last_error", "otf_version", "otf_version_string", "otf_guidance_evaluate_flat"}
UNBOUND_ENUMS = {"otf_guidance_flat"}


def test_every_header_function_is_bound(header):
    assert set(header.functions) - set(_library.declared) == UNBOUND


def test_structs_match_the_header(header):
    for cname, py in STRUCTS.items():
        fields = header.structs[cname]
        assert [f for f, _ in py._fields_] == [f.name for f in fields], cname
        for (fname, ftype), f in zip(py._fields_, fields):
            t = SCALARS[f.base]
            assert ftype == (t * f.array_len if f.array_len else t), (cname, fname)


def test_enums_match_the_header(header):
    assert set(C_ENUMS) == set(header.enums) - UNBOUND_ENUMS
    for cname, (py, prefix) in C_ENUMS.items():
        assert {prefix + m.name: m.value for m in py} == header.enums[cname], cname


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
