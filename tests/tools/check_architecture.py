#!/usr/bin/env python3
"""The architecture check (CTest `architecture`, docs/architecture.md): every #include of lib/,
include/, cli/, apps/ and examples/ against the rule table below, and the folder graph of lib/
(lib/X -> lib/Y when a file of X includes one of Y) for cycles.

    python3 tests/tools/check_architecture.py [SOURCE_DIR] [--graph]

Prints each violation as `file:line: rule: what` and exits 1; exits 0 printing one summary line
when there is none (--graph prints the folder graph too). A folder of lib/ that is not in the
table fails until it is added to it, with its floor and what it may include. Python 3, stdlib only.
"""

import os
import re
import sys

# ---- The rule table --------------------------------------------------------------------------

# The floors of lib/: folder -> (floor, the folders of lib/ its files may include). A folder may
# include only folders on lower floors (the table itself is checked for that), so the allowed
# graph has no cycle; the includes found must be edges of it. Every folder may include
# include/'s public headers and its own files.
LIB_FLOORS = {
    # 0: nothing of prt below them.
    "core": (0, set()),                       # prt::Error and fail, checked arithmetic, kPi
    "homework": (0, set()),                   # the GAMES202 homework's files: include/ only
    # 1
    "common": (1, {"core"}),                  # text, whole-file reads, asset paths
    "sh": (1, {"core"}),                      # SH basis, rotation, windows
    "trace": (1, {"core"}),                   # Embree: device, BVH, rays
    # 2
    "compute": (2, {"core", "common", "sh"}),  # the engine: OpenCL and the host oracle
    "image": (2, {"core", "common"}),         # EXR, HDR, PNG, JPEG decoding
    "mesh": (3, {"core", "common", "image"}),  # mesh file loaders (a glTF texture decodes through lib/image)
    "transport": (2, {"core", "sh"}),         # struct prt_transport: storage, rows, join
    # 3
    "context": (3, {"core", "compute", "trace"}),   # struct prt_context
    "env": (3, {"core", "common", "sh", "compute", "image"}),  # environment projection
    # 4
    "scene": (4, {"core", "context", "trace", "mesh"}),  # struct prt_scene: meshes flattened, commit
    # 5
    "io": (5, {"core", "common", "sh", "mesh", "scene", "transport"}),  # formats, the one writer
    "bake": (5, {"core", "sh", "compute", "trace", "context", "scene", "transport"}),  # the bakes
    # 6: the C boundary, on everything.
    "api": (6, {"core", "homework", "common", "sh", "trace", "compute", "image", "mesh", "transport",
                "context", "env", "scene", "io", "bake"}),
}

# The files of include/ (the public, installed headers); prt_version.h is generated from
# include/prt_version.h.in into the build tree, and prt-render's web_assets.hpp (the WebGL page's
# viewer.html and viewer.js as strings) by examples/render/web/embed.cmake.
PUBLIC = "include"
GENERATED = {"prt_version.h": "include/prt_version.h.in", "web_assets.hpp": "examples/render/web/embed.cmake"}

# Outside lib/: area -> what its files may include besides include/ and their own area.
OTHER_AREAS = {
    "include": set(),                         # the C API and its C++ wrapper: nothing else
    "apps/common": set(),                     # what the tools share: the public API only
    "cli": {"apps/common"},                   # prt: the public API and apps/common
    "examples": {"apps/common"},              # prt-render, prt-view: never cli/ nor lib/
}

# Third-party headers (<...> or "...") that only one folder may include: prefix -> (folder, why).
THIRD_PARTY = [
    (("embree3/", "embree4/"), "lib/trace", "Embree only in lib/trace"),
    (("CL/", "OpenCL/"), "lib/compute/opencl", "OpenCL only in lib/compute/opencl"),
]

# Headers of a lib folder that other folders may not include: the engine's back ends stay
# behind compute/engine.hpp.
PRIVATE_SUBFOLDERS = {
    "compute/opencl/": "lib/compute",
    "compute/host/": "lib/compute",
}

# The largest file of lib/ allowed, in lines.
MAX_LINES = 500

SCANNED = ["lib", "include", "cli", "apps", "examples"]
SOURCE_EXT = (".c", ".cpp", ".cc", ".h", ".hpp", ".in")
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')

# ----------------------------------------------------------------------------------------------


def rel(path, root):
    return os.path.relpath(path, root).replace(os.sep, "/")


def area_of(path):
    """The area of a repository path: ('lib', folder) for lib/<folder>/..., else ('area', name)."""
    parts = path.split("/")
    if parts[0] == "lib":
        return ("lib", parts[1] if len(parts) > 2 else "")
    if parts[0] == "apps":
        return ("area", "apps/" + parts[1] if len(parts) > 2 else "apps")
    return ("area", parts[0])


def resolve(root, including, name):
    """The repository path a quoted include names, searched as the build does: the including
    file's folder, then lib/, include/ and apps/common/; None when it names no file here."""
    if name in GENERATED:
        return GENERATED[name]
    for base in (os.path.dirname(including), "lib", PUBLIC, "apps/common"):
        candidate = os.path.normpath(os.path.join(base, name)).replace(os.sep, "/")
        if os.path.isfile(os.path.join(root, candidate)):
            return candidate
    return None


def sources(root):
    for top in SCANNED:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames.sort()
            for f in sorted(filenames):
                if f.endswith(SOURCE_EXT):
                    yield rel(os.path.join(dirpath, f), root)


def check_table(errors):
    for folder, (floor, allowed) in sorted(LIB_FLOORS.items()):
        for other in sorted(allowed):
            if other not in LIB_FLOORS:
                errors.append(f"tests/tools/check_architecture.py: rule table: lib/{folder} may include "
                              f"lib/{other}, which the table does not have")
            elif LIB_FLOORS[other][0] >= floor:
                errors.append(f"tests/tools/check_architecture.py: rule table: lib/{folder} (floor {floor}) "
                              f"may include lib/{other} (floor {LIB_FLOORS[other][0]}): only lower floors")


def find_cycles(graph):
    """One shortest cycle, and its members, per strongly connected component of more than one
    folder (Tarjan)."""
    index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                sccs.append(set(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    cycles = []
    for comp in sccs:
        start = min(comp)
        # The shortest way back to start inside the component (breadth first).
        prev, frontier, found = {start: None}, [start], None
        while frontier and found is None:
            nxt = []
            for v in frontier:
                for w in sorted(graph.get(v, ())):
                    if w not in comp:
                        continue
                    if w == start:
                        found = v
                        break
                    if w not in prev:
                        prev[w] = v
                        nxt.append(w)
                if found is not None:
                    break
            frontier = nxt
        path, v = [], found
        while v is not None:
            path.append(v)
            v = prev[v]
        cycles.append((list(reversed(path)) + [start], sorted(comp)))
    return cycles


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    root = os.path.abspath(args[0] if args else os.path.join(os.path.dirname(__file__), "..", ".."))
    show_graph = "--graph" in argv
    errors = []
    check_table(errors)
    graph = {}      # lib folder -> lib folders it includes
    example = {}    # (from, to) -> the first file:line of that edge
    files = includes = 0
    for path in sources(root):
        files += 1
        kind, area = area_of(path)
        if kind == "lib" and area not in LIB_FLOORS:
            errors.append(f"{path}:1: unknown folder: lib/{area or '(top)'} is not in the rule table of "
                          f"tests/tools/check_architecture.py: add it with its floor and what it may include")
            continue
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            lines = f.readlines()
        if kind == "lib" and len(lines) > MAX_LINES:
            errors.append(f"{path}:{len(lines)}: file size: {len(lines)} lines, more than the {MAX_LINES} "
                          f"a file of lib/ may have")
        for n, line in enumerate(lines, 1):
            m = INCLUDE_RE.match(line)
            if not m:
                continue
            includes += 1
            quote, name = m.groups()
            at = f"{path}:{n}"
            for prefixes, owner, why in THIRD_PARTY:
                if name.startswith(prefixes) and not (path + "/").startswith(owner + "/"):
                    errors.append(f"{at}: {why}: includes <{name}>")
            if quote == "<":
                continue
            target = resolve(root, path, name)
            if target is None:
                errors.append(f"{at}: unresolved: \"{name}\" names no file of lib/, include/, apps/common "
                              f"or {os.path.dirname(path)}/")
                continue
            tkind, tarea = area_of(target)
            if kind == "lib":
                if tkind == "area" and tarea == PUBLIC:
                    continue
                if tkind != "lib":
                    errors.append(f"{at}: lib/{area} includes {target}: lib/ includes only lib/ and include/")
                    continue
                if tarea not in LIB_FLOORS:
                    errors.append(f"{at}: unknown folder: {target} is in lib/{tarea}, which is not in the "
                                  f"rule table of tests/tools/check_architecture.py")
                    continue
                for prefix, owner in PRIVATE_SUBFOLDERS.items():
                    if name.startswith(prefix) and not (path + "/").startswith(owner + "/"):
                        errors.append(f"{at}: lib/{area} includes {name}: outside {owner} only "
                                      f"compute/engine.hpp (the back ends stay behind the engine)")
                if tarea == area:
                    continue
                graph.setdefault(area, set()).add(tarea)
                example.setdefault((area, tarea), f"{at} includes \"{name}\"")
                floor, allowed = LIB_FLOORS[area]
                if tarea not in allowed:
                    tfloor = LIB_FLOORS[tarea][0]
                    if area == "homework":
                        why = "lib/homework includes only include/'s public headers and its own files"
                    elif area == "core":
                        why = "lib/core includes nothing of lib/"
                    elif area == "common":
                        why = "lib/common includes only lib/core"
                    elif tfloor >= floor:
                        why = f"lib/{area} (floor {floor}) may not include lib/{tarea} (floor {tfloor}): not below it"
                    else:
                        why = (f"lib/{area} may include only " +
                               (", ".join(f"lib/{a}" for a in sorted(allowed)) or "nothing of lib/"))
                    errors.append(f"{at}: lib/{area} -> lib/{tarea}: {why} (includes \"{name}\")")
            else:
                if tarea == area or (tkind == "area" and tarea == PUBLIC):
                    continue
                if tkind == "lib":
                    errors.append(f"{at}: {area}/ includes {target}: nothing outside lib/ includes lib/ "
                                  f"(the tools and examples use the public headers of include/)")
                elif tarea not in OTHER_AREAS.get(area, set()):
                    errors.append(f"{at}: {area}/ includes {target}: {area}/ may include only include/" +
                                  "".join(f", {a}/" for a in sorted(OTHER_AREAS.get(area, set()))) +
                                  f" and its own files")
    for cycle, comp in find_cycles(graph):
        hops = "; ".join(example[(a, b)] for a, b in zip(cycle, cycle[1:]))
        errors.append("lib/: cycle: " + " -> ".join(f"lib/{c}" for c in cycle) + f" ({hops})" +
                      (f"; every folder of {{{', '.join('lib/' + c for c in comp)}}} reaches every other"
                       if len(comp) > len(cycle) - 1 else ""))
    if show_graph:
        for folder in sorted(graph, key=lambda f: (LIB_FLOORS.get(f, (99,))[0], f)):
            print(f"lib/{folder} -> " + ", ".join(f"lib/{t}" for t in sorted(graph[folder])))
    for e in errors:
        print(e)
    edges = sum(len(v) for v in graph.values())
    if errors:
        print(f"architecture: {len(errors)} violation(s) in {files} files, {includes} includes")
        return 1
    print(f"architecture: {files} files, {includes} includes, {edges} folder edges of lib/, no violation, no cycle")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
