"""Turns prt.h into what cffi's cdef accepts.

cffi parses plain C declarations only: no preprocessor (except `#define NAME <integer>`), no
attributes, no `extern "C"`. `preprocess()` is a small preprocessor for exactly what a C header
like prt.h uses: comments, line continuations, include guards, `#if/#ifdef/#ifndef/#elif/#else`
over `defined(...)` and integers, object-like `#define`s (integer constants are kept as
constants, export-attribute macros such as PRT_API are expanded to nothing) and `#include`:
`#include <...>` is dropped (cffi knows size_t and the <stdint.h> types); `#include "..."` is
read in from `include_dirs` when they are given (prt.h includes the generated prt_version.h),
else dropped too. It has no cffi dependency, so it is tested on its own
(tests/python/test_header.py).
"""
import os
import re

__all__ = ["preprocess", "HeaderError"]


class HeaderError(ValueError):
    """The header uses a preprocessor construct this small preprocessor does not handle."""


_TOKEN_OR_LITERAL = re.compile(r'"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'|/\*.*?\*/|//[^\n]*', re.S)
_ATTRIBUTE = re.compile(r"__attribute__\s*\(\((?:[^()]|\((?:[^()]|\([^()]*\))*\))*\)\)|__declspec\s*\([^()]*\)")
_EXTERN_C_BLOCK = re.compile(r'extern\s+"C"\s*\{')


def _strip_comments(text):
    """Removes /* */ and // comments (a comment becomes one space), leaving string literals."""

    def keep_literals(m):
        s = m.group(0)
        if s.startswith("/*"):
            return " " + "\n" * s.count("\n")  # keep line numbers for error messages
        if s.startswith("//"):
            return " "
        return s

    return _TOKEN_OR_LITERAL.sub(keep_literals, text)


_QUOTED_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"\n]+)"[^\n]*$', re.M)


def _expand_includes(text, include_dirs, depth=0, seen=None):
    """Replaces each `#include "name"` line by the text of the first include_dirs/name. Each file
    is read in once (as its include guard would have it): prt.h includes prt_homework.h, which
    includes prt.h."""
    seen = set() if seen is None else seen

    def read(m):
        name = m.group(1)
        for d in include_dirs:
            path = os.path.join(d, name)
            if os.path.isfile(path):
                key = os.path.realpath(path)
                if key in seen:
                    return ""
                seen.add(key)
                if depth >= 16:
                    raise HeaderError('#include "%s": includes nested too deep' % name)
                with open(path, encoding="utf-8") as f:
                    return _expand_includes(f.read(), include_dirs, depth + 1, seen)
        raise HeaderError('#include "%s": not found in %s' % (name, ", ".join(include_dirs) or "no folder"))

    return _QUOTED_INCLUDE.sub(lambda m: read(m), text)


def _logical_lines(text):
    """Joins backslash-continued lines; yields (line_number, line)."""
    number, pending, start = 0, "", 0
    for number, line in enumerate(text.split("\n"), 1):
        if not pending:
            start = number
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        yield start, pending + line
        pending = ""
    if pending:
        yield start, pending


_EXPR_TOKEN = re.compile(r"\s*(?:(0[xX][0-9a-fA-F]+|\d+)[uUlL]*|([A-Za-z_]\w*)|(&&|\|\||<<|>>|[<>=!]=|[-+*/%<>!~&|^()]))")


def _eval_int(expr, macros):
    """Evaluates a preprocessor integer expression (#if, or a #define's value); None when it is
    not one. Identifiers that are not integer macros count as 0, as in C."""
    expr = re.sub(r"\bdefined\s*\(\s*(\w+)\s*\)|\bdefined\s+(\w+)",
                  lambda m: "1" if (m.group(1) or m.group(2)) in macros else "0", expr)
    py, pos = [], 0
    while pos < len(expr):
        m = _EXPR_TOKEN.match(expr, pos)
        if not m or m.end() == pos:
            if expr[pos:].strip():
                return None
            break
        pos = m.end()
        number, ident, op = m.groups()
        if number:
            py.append(str(int(number, 0) if not re.fullmatch(r"0\d+", number) else int(number, 8)))
        elif ident:
            value = macros.get(ident)
            py.append("(%d)" % value if isinstance(value, int) else "0")
        else:
            py.append({"&&": " and ", "||": " or ", "!": " not ", "/": "//"}.get(op, op))
    if not py:
        return None
    try:
        value = eval("".join(py), {"__builtins__": {}}, {})  # only numbers and operators remain
    except Exception:
        return None
    return int(value)


def preprocess(text, include_dirs=None):
    """Returns (cdef_text, constants): declarations cffi's cdef accepts, and the header's integer
    macros as a dict {name: int}, also emitted into cdef_text as `#define NAME value` so that
    they appear on the loaded library (lib.PRT_MAX_ORDER). include_dirs: the folders searched,
    in order, for `#include "..."` (HeaderError when a file is in none); None drops them."""
    if include_dirs is not None:
        text = _expand_includes(text, list(include_dirs))
    text = _strip_comments(text)
    macros = {}  # name -> int, or the token string it expands to
    constants = {}
    out = []
    # Each frame: [this branch active, some branch of this #if already taken, parent active].
    stack = []
    active = True
    for number, raw in _logical_lines(text):
        line = raw.strip()
        if not line.startswith("#"):
            if active and line:
                out.append(raw)
            continue
        m = re.match(r"#\s*(\w*)\s*(.*)", line)
        directive, rest = m.group(1), m.group(2).strip()
        if directive in ("if", "ifdef", "ifndef"):
            if directive == "ifdef":
                cond = rest.split()[0] in macros if rest else False
            elif directive == "ifndef":
                cond = rest.split()[0] not in macros if rest else True
            else:
                value = _eval_int(rest, macros)
                if value is None:
                    raise HeaderError("line %d: cannot evaluate #if %s" % (number, rest))
                cond = bool(value)
            stack.append([active and cond, cond, active])
            active = active and cond
        elif directive == "elif":
            if not stack:
                raise HeaderError("line %d: #elif without #if" % number)
            frame = stack[-1]
            value = _eval_int(rest, macros)
            if value is None:
                raise HeaderError("line %d: cannot evaluate #elif %s" % (number, rest))
            cond = bool(value) and not frame[1]
            frame[0] = frame[2] and cond
            frame[1] = frame[1] or bool(value)
            active = frame[0]
        elif directive == "else":
            if not stack:
                raise HeaderError("line %d: #else without #if" % number)
            frame = stack[-1]
            frame[0] = frame[2] and not frame[1]
            frame[1] = True
            active = frame[0]
        elif directive == "endif":
            if not stack:
                raise HeaderError("line %d: #endif without #if" % number)
            active = stack.pop()[2]
        elif not active:
            continue
        elif directive == "define":
            dm = re.match(r"([A-Za-z_]\w*)(\()?\s*(.*)", rest)
            if not dm:
                raise HeaderError("line %d: malformed #define" % number)
            name, is_function, body = dm.group(1), dm.group(2), dm.group(3).strip()
            if is_function:
                continue  # function-like macros are not part of what cffi can declare
            value = _eval_int(body, macros) if body else None
            if value is not None:
                macros[name] = value
                constants[name] = value
            else:
                macros[name] = body  # substituted into declarations below (PRT_API and the like)
        elif directive == "undef":
            macros.pop(rest.split()[0], None)
            constants.pop(rest.split()[0], None)
        elif directive in ("include", "pragma", ""):
            continue
        elif directive == "error":
            raise HeaderError("line %d: #error %s" % (number, rest))
        else:
            raise HeaderError("line %d: unsupported directive #%s" % (number, directive))
    if stack:
        raise HeaderError("unterminated #if")

    body = "\n".join(out)
    token_macros = {k: v for k, v in macros.items() if isinstance(v, str)}
    if token_macros:
        pattern = re.compile(r"\b(" + "|".join(map(re.escape, token_macros)) + r")\b")
        for _ in range(8):  # macros that expand to macros, a few levels deep
            body, n = pattern.subn(lambda m: token_macros[m.group(1)], body)
            if not n:
                break
    body = _ATTRIBUTE.sub("", body)
    # extern "C" outside an #ifdef __cplusplus guard (not valid C, but seen in headers): drop it
    # and the brace that closes its block, the last one in the file.
    body, n = _EXTERN_C_BLOCK.subn("", body)
    if n:
        body = "".join(body.rsplit("}", n))
    defines = "".join("#define %s %d\n" % (k, v) for k, v in constants.items())
    return defines + body + "\n", constants
