"""Finds libprt and prt.h, reads the header into cffi (ABI mode) and opens the library.

Lookup order (the first that exists wins; README.md, "Where the library comes from"):

1. ``PRT_LIBRARY``: the path of libprt.so (an explicit choice beats an installed copy). Its
   header: ``PRT_INCLUDE`` if set, else the source tree recorded in the build folder's
   CMakeCache.txt (``<build>/lib/libprt.so`` -> ``<source>/include/prt.h``), else
   ``<libdir>/prt.h``, else ``<libdir>/../include/prt.h`` (an installed prefix).
2. The copy inside the package: ``prt/_lib/libprt.so`` and ``prt/_lib/prt.h``, put there by
   ``pip install`` (setup.py).
3. A build folder: ``PRT_BUILD_DIR`` if set, else the ``build/`` folder of the repository this
   file sits in (``bindings/python/prt`` -> the repository root); its ``lib/libprt.so``, and
   the repository's ``include/prt.h``.

``PRT_INCLUDE`` (a file, or a folder holding prt.h) overrides the header in every case.

prt.h includes ``prt_version.h``, which CMake generates: it is looked for beside prt.h (an
installed prefix, the package), then in the ``generated/`` folder of the library's build
folder, of ``PRT_BUILD_DIR``, and of the repository's ``build/`` (``include_dirs``).
"""
import os
import re
import sys
import warnings

import cffi

from ._header import HeaderError, preprocess

_HERE = os.path.dirname(os.path.abspath(__file__))
_REPO = os.path.normpath(os.path.join(_HERE, "..", "..", ".."))
_LIB_NAME = "libprt.dylib" if sys.platform == "darwin" else "libprt.so"


def _header_from_env():
    inc = os.environ.get("PRT_INCLUDE")
    if not inc:
        return None
    return os.path.join(inc, "prt.h") if os.path.isdir(inc) else inc


def _source_dir_of_build(build_dir):
    """The source folder CMake recorded for a build folder, or None."""
    try:
        with open(os.path.join(build_dir, "CMakeCache.txt"), encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return line.split("=", 1)[1].strip()
    except OSError:
        pass
    return None


def _header_near(library):
    libdir = os.path.dirname(os.path.abspath(library))
    candidates = []
    src = _source_dir_of_build(os.path.dirname(libdir))
    if src:
        candidates.append(os.path.join(src, "include", "prt.h"))
    candidates += [os.path.join(libdir, "prt.h"), os.path.join(libdir, "..", "include", "prt.h"),
                   os.path.join(_REPO, "include", "prt.h")]
    for c in candidates:
        if os.path.isfile(c):
            return os.path.normpath(c)
    return os.path.normpath(candidates[0])


def include_dirs(header, library=None):
    """The folders searched for the files prt.h includes (prt_version.h), in order."""
    dirs = [os.path.dirname(os.path.abspath(header))]
    builds = [os.path.dirname(os.path.dirname(os.path.abspath(library)))] if library else []
    if os.environ.get("PRT_BUILD_DIR"):
        builds.append(os.environ["PRT_BUILD_DIR"])
    builds.append(os.path.join(_REPO, "build"))
    for b in builds:
        g = os.path.normpath(os.path.join(b, "generated"))
        if g not in dirs:
            dirs.append(g)
    return dirs


def locate():
    """Returns (library, header, how): the files the lookup order above picks, and which rule
    picked them. Raises ImportError listing what was tried when nothing is found."""
    tried = []
    env_header = _header_from_env()

    lib = os.environ.get("PRT_LIBRARY")
    if lib:
        if not os.path.isfile(lib):
            raise ImportError("prt: PRT_LIBRARY=%s does not exist" % lib)
        return lib, env_header or _header_near(lib), "PRT_LIBRARY"
    tried.append("PRT_LIBRARY (unset)")

    packaged = os.path.join(_HERE, "_lib", _LIB_NAME)
    if os.path.isfile(packaged):
        return packaged, env_header or os.path.join(_HERE, "_lib", "prt.h"), "package"
    tried.append(packaged)

    build = os.environ.get("PRT_BUILD_DIR") or os.path.join(_REPO, "build")
    lib = os.path.join(build, "lib", _LIB_NAME)
    if os.path.isfile(lib):
        return lib, env_header or _header_near(lib), "PRT_BUILD_DIR" if os.environ.get("PRT_BUILD_DIR") else "repository build"
    tried.append(lib)
    raise ImportError(
        "prt: cannot find libprt; tried " + ", ".join(tried) + ". Build it (`make` at the repository "
        "root), then `pip install ./bindings/python`, or set PRT_LIBRARY=/path/to/libprt.so "
        "(and PRT_INCLUDE=/path/to/include if prt.h is not beside the build).")


def load():
    """Returns (ffi, lib, constants, library_path, header_path)."""
    library, header, how = locate()
    try:
        with open(header, encoding="utf-8") as f:
            text = f.read()
        # The homework's calls (prt_homework.h, which includes prt.h; prt.h does not include it).
        homework = os.path.join(os.path.dirname(header), "prt_homework.h")
        if os.path.exists(homework):
            with open(homework, encoding="utf-8") as f:
                text += "\n" + f.read()
    except OSError as e:
        raise ImportError("prt: cannot read the header %s (found the library %s through %s): %s"
                          % (header, library, how, e)) from e
    try:
        cdef, constants = preprocess(text, include_dirs(header, library))
    except HeaderError as e:
        raise ImportError("prt: cannot read the header %s (found the library %s through %s): %s"
                          % (header, library, how, e)) from e
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    lib = ffi.dlopen(library)
    header_version = "%d.%d.%d" % (constants["PRT_VERSION_MAJOR"], constants["PRT_VERSION_MINOR"],
                                   constants["PRT_VERSION_PATCH"])
    library_version = ffi.string(lib.prt_version()).decode()
    if header_version != library_version:
        # The descriptor structs are laid out from the header: a mismatch would corrupt calls.
        raise ImportError("prt: %s is version %s but %s declares %s; point PRT_INCLUDE at the "
                          "header it was built from" % (library, library_version, header, header_version))
    missing = []
    # Function names: a name before "(", but not a return type before "(*" (the callback types,
    # `typedef prt_status (*prt_homework_outputs_fn)(...)`).
    for name in sorted(set(re.findall(r"\b(prt_\w+)\s*\((?!\s*\*)", cdef))):
        try:
            getattr(lib, name)
        except AttributeError:
            missing.append(name)
        except Exception:
            pass  # a typedef'd function pointer type such as prt_progress_fn
    if missing:
        # The descriptor sizes keep old and new structs apart, but these calls would fail.
        warnings.warn("prt: %s lacks %s, which %s declares: the library is older than the header "
                      "(rebuild it: make)" % (library, ", ".join(missing), header), RuntimeWarning, stacklevel=2)
    return ffi, lib, constants, library, header
