"""The manual runs (issue 27, item 4): the ```python blocks of bindings/python/README.md and of
README.md's "Using it from Python" section, each file's blocks in order in one namespace, from
the repository root, with every warning an error (the quick start prints none); and the
examples in the docstrings of every module of the package (doctest), with `prt`, `np`, `os`,
`ctx` (a Context), `scene` (tests/data/meshes/bunny_5k.obj, committed) and `tmp` (a fresh
folder) defined. Every public call of the package has an example (>>>) in its docstring.

Blocks and docstrings that use trimesh or dask.distributed are skipped without them (the
`[test]` extra installs both)."""
import doctest
import importlib
import inspect
import os
import re
import warnings

import numpy as np
import pytest

import prt
from conftest import BUNNY, REPO

MODULES = ["prt", "prt._ffi", "prt._images", "prt._mesh", "prt._sh", "prt._context", "prt._transport",
           "prt._texels", "prt._bake_settings", "prt._scene", "prt._outputs", "prt._homework_api", "prt._job",
           "prt.homework", "prt.distributed"]


def _have(module):
    try:
        importlib.import_module(module)
        return True
    except ImportError:
        return False


def python_blocks(path, section=None):
    """The ```python blocks of a markdown file (of its `## section` only, when given)."""
    text = open(os.path.join(REPO, path), encoding="utf-8").read()
    if section is not None:
        start = text.index("\n## " + section + "\n")
        end = text.find("\n## ", start + 1)
        text = text[start:end if end > 0 else len(text)]
    return re.findall(r"^```python\n(.*?)^```$", text, flags=re.S | re.M)


@pytest.mark.parametrize("path, section", [("bindings/python/README.md", None),
                                           ("README.md", "Using it from Python")], ids=["bindings-readme", "readme"])
def test_the_readmes_python_blocks_run_without_a_warning(path, section, monkeypatch, tmp_path, capsys):
    blocks = python_blocks(path, section)
    assert blocks, "no ```python block in %s" % path
    monkeypatch.chdir(REPO)
    namespace = {"__name__": "__readme__"}
    for i, block in enumerate(blocks):
        for module in ("trimesh", "distributed"):
            if re.search(r"^\s*(import|from) %s\b" % module, block, flags=re.M) and not _have(module):
                pytest.skip("block %d of %s needs %s" % (i + 1, path, module))
        block = block.replace('out = "out"', 'out = %r' % str(tmp_path))  # what the blocks write: a scratch folder
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                exec(compile(block, "%s, block %d" % (path, i + 1), "exec"), namespace)
            except Exception as e:
                raise AssertionError("%s, python block %d failed:\n%s" % (path, i + 1, block)) from e
    capsys.readouterr()


@pytest.fixture(scope="module")
def doc_globals(ctx, tmp_path_factory):
    scene = prt.Scene(ctx)
    scene.load_mesh(BUNNY)
    scene.commit()
    return {"prt": prt, "np": np, "os": os, "ctx": ctx, "scene": scene, "tmp": str(tmp_path_factory.mktemp("doc"))}


def _needs(test):
    """The optional module a docstring's example imports, or None."""
    for module in ("trimesh", "distributed"):
        if re.search(r"\b(import|from) (dask\.)?%s\b" % module, test.docstring or ""):
            return module
    return None


@pytest.mark.parametrize("name", MODULES)
def test_the_docstrings_examples_run(name, doc_globals, monkeypatch, tmp_path):
    module = importlib.import_module(name)
    monkeypatch.chdir(REPO)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in doctest.DocTestFinder().find(module, name) if t.examples]
    skipped = []
    for test in tests:
        module_needed = _needs(test)
        if module_needed and not _have(module_needed):
            skipped.append(test.name)
            continue
        test.globs = dict(doc_globals, tmp=str(tmp_path))
        with warnings.catch_warnings(record=True):  # a docstring may show a warning's cause
            warnings.simplefilter("always")
            runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, "%d of %d examples of %s failed (above)" % (result.failed, result.attempted, name)
    if skipped:
        pytest.skip("needs trimesh or dask.distributed: %s" % ", ".join(skipped))


def _public_calls():
    """(name, object) of every public function, class, method and property prt exports."""
    out = []
    for name in prt.__all__:
        obj = getattr(prt, name)
        if inspect.isclass(obj):
            if issubclass(obj, (BaseException, Warning)):
                continue
            out.append((name, obj))
            for attr, value in vars(obj).items():
                if attr.startswith("_") or not (callable(value) or isinstance(value, (property, classmethod,
                                                                                      staticmethod))):
                    continue
                out.append(("%s.%s" % (name, attr), value))
        elif inspect.isfunction(obj):
            out.append((name, obj))
    distributed = importlib.import_module("prt.distributed")
    for module, names in ((prt.homework, ("bake", "read_light", "read_transport_txt")), (distributed, ("bake",))):
        out += [("%s.%s" % (module.__name__, n), getattr(module, n)) for n in names]
    return out


def test_every_public_call_has_an_example():
    missing = []
    for name, obj in _public_calls():
        target = obj.__func__ if isinstance(obj, (classmethod, staticmethod)) else obj
        doc = inspect.getdoc(target.fget if isinstance(target, property) else target) or ""
        if ">>>" not in doc:
            missing.append(name)
    assert not missing, "docstrings without an example: %s" % ", ".join(missing)
