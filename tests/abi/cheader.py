"""A reader for the public headers: the OTF_API functions, enums and structs they declare.

The headers follow common.h's narrow dialect (one declaration per statement, no macros but
include guards, OTF_API and the generated version), so a small parser suffices. The ABI
tests for the bindings use it: the LabVIEW subset, the MATLAB loadlibrary rules and the
Python binding's signature table are all checked against what the headers say.
"""
import pathlib
import re
from dataclasses import dataclass, field


@dataclass
class Param:
    type: str           # normalised: "const double *", "otf_scene *", "size_t"
    name: str
    array_len: int      # 0 unless declared as name[N]; such a parameter is a pointer

    @property
    def is_pointer(self) -> bool:
        return self.type.endswith("*") or self.array_len > 0

    @property
    def base(self) -> str:
        """The type without const and pointer stars: "double", "otf_scene"."""
        return self.type.replace("const", "").replace("*", "").strip()


@dataclass
class Function:
    name: str
    returns: str
    params: list
    header: str


@dataclass
class Header:
    functions: dict = field(default_factory=dict)
    enums: dict = field(default_factory=dict)     # enum name -> {member: value}
    structs: dict = field(default_factory=dict)   # struct name -> [Param] fields
    handles: set = field(default_factory=set)     # opaque typedef struct names
    raw: dict = field(default_factory=dict)       # header name -> text without comments


def strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def _normalise(decl: str) -> str:
    decl = re.sub(r"\s*\*\s*", " *", decl.strip())
    decl = re.sub(r"\s+", " ", decl)
    return decl.replace("* *", "**")


def parse_param(text: str) -> Param:
    text = _normalise(text)
    m = re.fullmatch(r"(.*?)\s*\b([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[\s*(\d+)\s*\])?", text)
    if not m:
        raise ValueError(f"cannot parse parameter {text!r}")
    ptype, name, n = m.group(1).strip(), m.group(2), m.group(3)
    ptype = re.sub(r"\s*(\*+)$", r" \1", ptype).replace(" **", " **")
    return Param(ptype.strip(), name, int(n) if n else 0)


def _declarators(field: str) -> list:
    """A field declaration with several names (double a, b, c) as one per name."""
    first, *rest = field.split(",")
    base = re.match(r"\s*((?:const\s+)?\w+)", first).group(1)
    return [first] + [f"{base} {name.strip()}" for name in rest]


def parse(include_dir, umbrella: str = "otforce/otforce.h", generated_dir=None,
          extra_dirs=()) -> Header:
    """Reads the umbrella header and, in order, every otforce header it includes
    (searched in include_dir, generated_dir, then extra_dirs)."""
    dirs = [pathlib.Path(include_dir)] + ([pathlib.Path(generated_dir)] if generated_dir else [])
    dirs += [pathlib.Path(d) for d in extra_dirs]
    out = Header()
    order = []

    def visit(rel: str):
        if rel in order:
            return
        path = next((d / rel for d in dirs if (d / rel).exists()), None)
        if path is None:
            raise FileNotFoundError(rel)
        text = strip_comments(path.read_text())
        for inc in re.findall(r'#\s*include\s*"([^"]+)"', text):
            visit(inc)
        order.append(rel)
        out.raw[rel] = text

    visit(umbrella)
    for rel in order:
        code = "\n".join(l for l in out.raw[rel].splitlines() if not l.lstrip().startswith("#"))
        code = code.replace('extern "C" {', " ").replace("}\n", "}\n")
        for m in re.finditer(r"typedef\s+enum\s+(\w+)\s*\{(.*?)\}\s*(\w+)\s*;", code, re.S):
            members = {}
            for item in m.group(2).split(","):
                if item.strip():
                    k, v = item.split("=")
                    members[k.strip()] = int(v.strip())
            out.enums[m.group(1)] = members
        for m in re.finditer(r"typedef\s+struct\s+(\w+)\s*\{(.*?)\}\s*(\w+)\s*;", code, re.S):
            out.structs[m.group(1)] = [parse_param(d) for f in m.group(2).split(";")
                                       if f.strip() for d in _declarators(f)]
        for m in re.finditer(r"typedef\s+struct\s+(\w+)\s+(\w+)\s*;", code):
            out.handles.add(m.group(1))
        for m in re.finditer(r"OTF_API\s+([^;]*?)\b(otf_\w+)\s*\(([^;]*?)\)\s*;", code, re.S):
            params = [] if m.group(3).strip() == "void" else [
                parse_param(p) for p in m.group(3).split(",")]
            out.functions[m.group(2)] = Function(m.group(2), _normalise(m.group(1)), params, rel)
    return out
