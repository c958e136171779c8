#!/usr/bin/env python3
"""The umbrella header stays loadable by MATLAB's loadlibrary (issue 8): its parser takes
the preprocessed header, so the checks run on both the source and what the C preprocessor
makes of it (without OTF_BUILDING and __cplusplus, as loadlibrary sees it):

  1. extern "C" only inside an #ifdef __cplusplus ... #endif block;
  2. no function returns a struct, or takes one, by value;
  3. none of the constructs loadlibrary's parser rejects or mis-reads after preprocessing:
     __attribute__, __declspec, inline, static, _Bool, unions, bit-fields, function
     pointers, varargs, anonymous structs or enums, enum values that are not literals.

usage: loadlibrary_lint.py CC INCLUDE_DIR GENERATED_DIR      check the real headers
       loadlibrary_lint.py CC --self-test                    each rule catches a bad header
"""
import os
import pathlib
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cheader  # noqa: E402

FORBIDDEN = [
    (r"__attribute__", "__attribute__"), (r"__declspec", "__declspec"),
    (r"\binline\b", "inline"), (r"\bstatic\b", "static"), (r"\b_Bool\b", "_Bool"),
    (r"\bunion\b", "a union"), (r"\(\s*\*\s*\w*\s*\)\s*\(", "a function pointer"),
    (r"\.\.\.", "varargs"), (r"\b(struct|enum)\s*\{", "an anonymous struct or enum"),
    (r"extern\s*\"C\"", 'extern "C" after preprocessing'),
    (r"^\s*[^;{}()]*\w+\s*:\s*\d+\s*;", "a bit-field"),
]
SCALAR_RETURNS = {"void", "int", "int32_t", "uint32_t", "double", "size_t", "const char *"}


def preprocessed(cc, include_dirs, umbrella="otforce/otforce.h"):
    """The umbrella header through the C preprocessor, keeping only the lines that come
    from our own headers (system headers are MATLAB's business)."""
    src = "#include \"%s\"\n" % umbrella
    args = [cc, "-E", "-x", "c", "-"] + ["-I" + d for d in include_dirs]
    out = subprocess.run(args, input=src, capture_output=True, text=True, check=True).stdout
    keep, ours = [], False
    roots = [str(pathlib.Path(d).resolve()) for d in include_dirs]
    for line in out.splitlines():
        m = re.match(r'#\s*\d+\s+"([^"]+)"', line)
        if m:
            ours = any(str(pathlib.Path(m.group(1)).resolve()).startswith(r) for r in roots)
        elif ours:
            keep.append(line)
    return "\n".join(keep)


def extern_c_guarded(name, source):
    """Problems with extern "C" in one header's source (comments stripped)."""
    problems = []
    lines = [l.strip() for l in cheader.strip_comments(source).splitlines()]
    depth_cpp = []
    for i, line in enumerate(lines):
        if re.match(r"#\s*if", line):
            depth_cpp.append(bool(re.match(r"#\s*(ifdef\s+__cplusplus|if\s+defined\s*\(?\s*__cplusplus)", line)))
        elif re.match(r"#\s*endif", line):
            depth_cpp and depth_cpp.pop()
        if 'extern "C"' in line and not (depth_cpp and depth_cpp[-1]):
            problems.append(f'{name}:{i + 1}: extern "C" outside #ifdef __cplusplus')
    return problems


def lint(cc, include_dir, generated_dir):
    problems = []
    inc = pathlib.Path(include_dir) / "otforce"
    for header in sorted(inc.glob("*.h")):
        problems += extern_c_guarded(header.name, header.read_text())
    code = preprocessed(cc, [include_dir, generated_dir])
    for pattern, what in FORBIDDEN:
        for m in re.finditer(pattern, code, re.M):
            line = code[:m.start()].count("\n")
            problems.append(f"preprocessed header, line {line + 1}: {what}: "
                            f"{code.splitlines()[line].strip()}")
    try:
        h = cheader.parse(include_dir, generated_dir=generated_dir)
    except ValueError as e:
        return problems + [f"a declaration that plain C parsers cannot read: {e}"], 0
    structs = set(h.structs)
    for fn in h.functions.values():
        if fn.returns not in SCALAR_RETURNS:
            problems.append(f"{fn.name} returns {fn.returns}: return a status and write outputs "
                            f"through pointers")
        for p in fn.params:
            if p.base in structs | h.handles and not p.is_pointer:
                problems.append(f"{fn.name}: parameter {p.name} passes {p.base} by value")
    return problems, len(h.functions)


BAD = {
    "extern": '#ifndef X\n#define X\nextern "C" {\nint otf_a(int x);\n}\n#endif\n',
    "struct return": "typedef struct otf_p { double x; } otf_p;\nOTF_API otf_p otf_b(void);\n",
    "struct by value": "typedef struct otf_p { double x; } otf_p;\nOTF_API int otf_c(otf_p p);\n",
    "callback": "OTF_API int otf_d(int (*cb)(int));\n",
    "inline": "static inline int otf_e(void) { return 0; }\n",
    "union": "typedef union otf_u { int a; double b; } otf_u;\n",
    "bit-field": "typedef struct otf_q { uint32_t a : 3; } otf_q;\n",
    "attribute": "OTF_API int otf_f(int x) __attribute__((deprecated));\n",
}


GOOD = ("typedef enum otf_k { OTF_K_A = 0, OTF_K_B = -2 } otf_k;\n"
        "typedef struct otf_h otf_h;\n"
        "typedef struct otf_o { uint32_t struct_size; double v[3]; } otf_o;\n"
        "#ifdef __cplusplus\nextern \"C\" {\n#endif\n"
        "OTF_API int otf_g(double *out, size_t capacity, otf_h *h, const otf_o *opts,\n"
        "                  const double p[3]);\nOTF_API const char *otf_s(int code);\n"
        "OTF_API void otf_h_free(otf_h *h);\n#ifdef __cplusplus\n}\n#endif\n")


def self_test(cc):
    failures = 0
    for what, body in list(BAD.items()) + [("nothing wrong", GOOD)]:
        with tempfile.TemporaryDirectory() as d:
            inc = pathlib.Path(d, "inc", "otforce")
            inc.mkdir(parents=True)
            (inc / "otforce.h").write_text(
                "#include <stdint.h>\n#define OTF_API\nOTF_API int otf_ok(double x);\n" + body)
            problems, n = lint(cc, str(inc.parent), str(inc.parent))
            if what == "nothing wrong" and (problems or n != 4):
                print(f"loadlibrary_lint: self-test: a good header was refused: {problems}")
                failures += 1
            elif what != "nothing wrong" and not problems:
                print(f"loadlibrary_lint: self-test: a header with a {what} passed")
                failures += 1
    print(f"loadlibrary_lint: self-test: {len(BAD) + 1 - failures} of {len(BAD) + 1} cases right")
    return 1 if failures else 0


def main():
    if len(sys.argv) == 3 and sys.argv[2] == "--self-test":
        return self_test(sys.argv[1])
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    problems, n = lint(*sys.argv[1:])
    if n < 10:
        problems.append(f"only {n} functions found: is the parser broken?")
    for p in problems:
        print("loadlibrary_lint:", p)
    if problems:
        return 1
    print(f"loadlibrary_lint: otforce.h is loadlibrary-clean ({n} functions)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
