"""The header preprocessing (prt/_header.py): cffi's cdef accepts the real prt.h, every function
it declares is bound, and the preprocessor handles what C headers use."""
import os
import re

import cffi
import pytest

import prt
from prt import _ffi, _loader
from prt._header import HeaderError, preprocess

from conftest import REPO


def real_header():
    with open(prt.header_path, encoding="utf-8") as f:
        return f.read()


def test_cdef_accepts_the_real_header():
    cdef, constants = preprocess(real_header(), _loader.include_dirs(prt.header_path, prt.library_path))
    ffi = cffi.FFI()
    ffi.cdef(cdef)  # raises CDefError on anything cffi cannot parse
    assert constants["PRT_MAX_ORDER"] == 64 == prt.MAX_ORDER
    v = constants
    assert v["PRT_VERSION_NUMBER"] == v["PRT_VERSION_MAJOR"] * 10000 + v["PRT_VERSION_MINOR"] * 100 + v["PRT_VERSION_PATCH"]
    assert "%d.%d.%d" % (v["PRT_VERSION_MAJOR"], v["PRT_VERSION_MINOR"], v["PRT_VERSION_PATCH"]) == prt.VERSION
    assert not re.search(r"^\s*#(?!define \w+ -?\d+$)", cdef, re.M), "only integer #defines reach cdef"
    assert "PRT_API" not in cdef and "extern" not in cdef and "__attribute__" not in cdef


def test_the_binding_reads_the_repository_header():
    assert os.path.samefile(prt.header_path, os.path.join(REPO, "include", "prt.h")) or "_lib" in prt.header_path


def declared_functions():
    """prt.h's functions, those of the headers it includes from its folder, and prt_homework.h's
    (a client of prt.h beside it, which the loader reads too)."""
    text = real_header()
    folder = os.path.dirname(prt.header_path)
    for name in re.findall(r'^\s*#\s*include\s*"([^"]+)"', text, re.M) + ["prt_homework.h"]:
        if os.path.isfile(os.path.join(folder, name)):
            with open(os.path.join(folder, name), encoding="utf-8") as f:
                text += f.read()
    return re.findall(r"\bPRT_API\b[^;(]*?\b(prt_\w+)\s*\(", text)


def test_the_homework_header_is_read_beside_prt_h():
    names = declared_functions()
    for name in ("prt_homework_bake", "prt_transport_read_homework", "prt_homework_scene_read",
                 "prt_transport_write_homework"):
        assert name in names
    assert prt.lib.PRT_HOMEWORK_SET_LDR == 256


def test_every_declared_function_is_loaded_and_bound():
    names = declared_functions()
    assert len(names) >= 30
    package = os.path.dirname(prt.__file__)
    source = ""
    for folder, _dirs, files in os.walk(package):
        for name in sorted(files):
            if name.endswith(".py"):
                with open(os.path.join(folder, name), encoding="utf-8") as f:
                    source += f.read()
    # The calls Python has a better form of: the homework's bake descriptor, whose job form
    # (prt_homework_job_*, the option table) is what prt.homework and prt.distributed run.
    not_bound = {"prt_homework_bake"}
    for name in names:
        assert hasattr(prt.lib, name), "%s is declared in %s but %s lacks it: rebuild the library" % (
            name, prt.header_path, prt.library_path)
        assert name in not_bound or re.search(r"\blib\.%s\b" % name, source), (
            "%s is declared in prt.h but no module of prt/ calls it: add it to the binding" % name)


def test_enum_values_come_from_the_header():
    assert prt.lib.PRT_ERROR_CANCELLED == prt.ERROR_CANCELLED == 9
    assert prt.lib.PRT_SAMPLER_STRATIFIED == _ffi._ENUMS["sampler"]["stratified"]


def test_extern_c_guards_attributes_and_continuations():
    text = r'''
    #ifndef GUARD_H
    #define GUARD_H
    #include <stdint.h>
    #if defined(_WIN32)
    #  define API __declspec(dllexport)
    #else
    #  define API __attribute__((visibility("default")))
    #endif
    #ifdef __cplusplus
    extern "C" {
    #endif
    #define LONG_ONE (1 + \
                      2) /* a comment with # and extern "C" { in it */
    #define HEX 0x10u
    #define EXPR (HEX * 2 + LONG_ONE)
    #define FN(x) ((x) + 1)
    // a line comment: #define NOT_A_MACRO 1
    typedef struct thing { int a; const char* s; } thing;
    API int thing_get(const thing* t, uint32_t* out);  /* trailing */
    #if HEX > 100
    int never(void);
    #elif LONG_ONE == 3 && !defined(NOPE)
    int taken(void);
    #else
    int not_taken(void);
    #endif
    #ifdef __cplusplus
    }
    #endif
    #endif
    '''
    cdef, constants = preprocess(text)
    assert constants == {"LONG_ONE": 3, "HEX": 16, "EXPR": 35}
    assert "taken(void)" in cdef and "never" not in cdef and "not_taken" not in cdef
    assert "NOT_A_MACRO" not in cdef and "FN" not in cdef and "API" not in cdef and "extern" not in cdef
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    assert ffi.sizeof("thing") > 0


def test_quoted_includes_are_read_from_the_include_dirs(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "ver.h").write_text("#ifndef VER_H\n#define VER_H\n#define V_MAJOR 3 /* c */\n#endif\n")
    text = '#include <stddef.h>\n#include "ver.h" /* generated */\n#include "ver.h"\n#define V (V_MAJOR * 100)\nint f(void);\n'
    cdef, constants = preprocess(text, [str(tmp_path / "a"), str(tmp_path / "b")])
    assert constants == {"V_MAJOR": 3, "V": 300}
    cffi.FFI().cdef(cdef)
    assert preprocess(text)[1] == {"V": 0}  # no include_dirs: dropped, as <...> always is
    with pytest.raises(HeaderError, match="ver.h"):
        preprocess(text, [str(tmp_path / "a")])


def test_the_version_comes_from_the_generated_header():
    # prt.h's part prt/prt_common.h includes it (prt.h is one header per object over its parts).
    with open(os.path.join(os.path.dirname(prt.header_path), "prt", "prt_common.h"), encoding="utf-8") as f:
        common = f.read()
    assert '#include "prt/prt_common.h"' in real_header()
    assert '#include "prt_version.h"' in common
    assert "#define PRT_VERSION_MAJOR" not in real_header() + common  # one place: CMakeLists.txt
    with open(os.path.join(REPO, "CMakeLists.txt"), encoding="utf-8") as f:
        declared = re.search(r"project\(prt VERSION (\d+\.\d+\.\d+)", f.read()).group(1)
    assert prt.VERSION == declared  # the library's, the header's and CMakeLists.txt's agree


def test_extern_c_without_a_guard_loses_its_brace():
    cdef, _ = preprocess('extern "C" {\nint f(void);\n}\n')
    cffi.FFI().cdef(cdef)


@pytest.mark.parametrize("text", ["#if 1\nint f(void);\n", "#endif\n", "#else\n", "#if foo(\n#endif\n",
                                  "#error no\n", "#line 3\n"])
def test_malformed_or_unsupported_preprocessor_input_raises(text):
    with pytest.raises(HeaderError):
        preprocess(text)
