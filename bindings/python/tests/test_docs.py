"""help() is enough to use the package: every public function, class, method and property
has a docstring, every result field its meaning and unit, every public function type hints,
and the functions that return numbers a lab reports name each of their parameters."""
import inspect
import typing

import otforce
from otforce import (calibration, drivers, frames, guidance, learning, metrics, physics,
                     scene, session, teleop, trap, vision)

MODULES = [calibration, drivers, frames, guidance, learning, metrics, physics, scene, session,
           teleop, trap, vision]
# Where every parameter must be explained in the docstring (units, meaning).
EXPLAINED = [calibration, learning, metrics, physics]


def public(module):
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj) or inspect.isclass(obj):
            yield f"{module.__name__}.{name}", obj


def members(cls):
    for name, obj in vars(cls).items():
        if name.startswith("_") and name != "__init__":
            continue
        if inspect.isfunction(obj) or isinstance(obj, property):
            yield name, obj


def is_ctypes_struct(obj):
    import ctypes
    return inspect.isclass(obj) and issubclass(obj, (ctypes.Structure, ctypes.Union))


def test_every_public_item_has_a_docstring():
    missing = []
    for module in MODULES:
        assert (module.__doc__ or "").strip(), module.__name__
        for qual, obj in public(module):
            if is_ctypes_struct(obj):
                continue  # the C structs mirror the headers; the result tuples document them
            if not (obj.__doc__ or "").strip():
                missing.append(qual)
            if inspect.isclass(obj) and not hasattr(obj, "_fields"):
                for name, member in members(obj):
                    if name == "__init__":
                        continue
                    if not ((member.__doc__ or "").strip()):
                        missing.append(f"{qual}.{name}")
    assert not missing, "no docstring: " + ", ".join(missing)


def test_every_result_field_is_explained():
    missing = []
    for module in MODULES:
        for qual, obj in public(module):
            if not (inspect.isclass(obj) and hasattr(obj, "_fields") and hasattr(obj, "of")):
                continue
            assert "fields of" not in obj.__doc__, qual
            for field in obj._fields:
                doc = getattr(obj, field).__doc__ or ""
                if doc.startswith("Alias for field number"):
                    missing.append(f"{qual}.{field}")
    assert not missing, "no field docstring: " + ", ".join(missing)


def test_public_functions_have_type_hints():
    missing = []
    for module in MODULES:
        for qual, obj in public(module):
            fns = [(qual, obj)] if inspect.isfunction(obj) else [
                (f"{qual}.{n}", m.fget if isinstance(m, property) else m)
                for n, m in (members(obj) if inspect.isclass(obj) else [])]
            for name, fn in fns:
                hints = typing.get_type_hints(fn)
                sig = inspect.signature(fn)
                params = [p for p in sig.parameters.values() if p.name != "self"]
                if any(p.name not in hints for p in params) or (
                        "return" not in hints and not name.endswith("__init__")):
                    missing.append(name)
    assert not missing, "incomplete type hints: " + ", ".join(missing)


def test_calibration_and_physics_explain_every_parameter():
    unexplained = []
    for module in EXPLAINED:
        for qual, obj in public(module):
            if not inspect.isfunction(obj):
                continue
            for p in inspect.signature(obj).parameters.values():
                if p.kind == p.VAR_KEYWORD:
                    continue
                if p.name not in obj.__doc__:
                    unexplained.append(f"{qual}({p.name})")
    assert not unexplained, "parameters the docstring does not explain: " + ", ".join(unexplained)


def test_help_of_psd_calibrate_says_units_and_requirements():
    doc = inspect.getdoc(calibration.psd_calibrate)
    for needed in ("sample_rate_hz", "Hz", "radius_um", "um", "temperature_c", "no default"):
        assert needed in doc, needed
    assert inspect.signature(calibration.psd_calibrate).parameters["radius_um"].default is \
        inspect.Parameter.empty


def test_kinds_and_roles_are_enums():
    assert issubclass(otforce.SphereKind, int) and otforce.SphereKind.ANCHOR.name == "ANCHOR"
    s = vision.Sphere(*([0] * len(vision.Sphere._fields)))
    assert isinstance(vision.Sphere.of(s.struct()).kind, otforce.SphereKind)
