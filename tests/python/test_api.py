"""The API as users meet it: every public name has a docstring with an example that runs
(doctest, in tests/scripts where the examples' small files are), the type stubs name exactly
what the module defines, and help() works."""

import ast
import doctest
import inspect
import os
import pathlib
import pydoc

import numpy as np
import pytest

import dynroute
from dynroute import _dynroute
from oracle import SCRIPTS

PUBLIC = [name for name in dynroute.__all__ if name != "__version__"]


def test_all_names_what_the_core_defines():
    core = {n for n in dir(_dynroute) if not n.startswith("_")}
    assert set(PUBLIC) == core


@pytest.mark.parametrize("name", PUBLIC)
def test_every_public_name_has_a_docstring_with_an_example(name):
    obj = getattr(dynroute, name)
    doc = inspect.getdoc(obj) or ""
    assert len(doc) > 40, f"{name} has no real docstring"
    assert ">>>" in doc, f"{name}'s docstring has no example"


@pytest.mark.parametrize("name", PUBLIC)
def test_every_method_and_property_is_documented(name):
    obj = getattr(dynroute, name)
    if not inspect.isclass(obj) or issubclass(obj, BaseException):
        return
    for member, value in vars(obj).items():
        if member.startswith("_"):
            continue
        doc = (inspect.getdoc(value) or "").strip()
        if callable(value):  # pybind11 writes the signature first: a doc must say more
            doc = doc.split("\n", 1)[1].strip() if "\n" in doc else ""
        assert doc, f"{name}.{member} has no docstring"


@pytest.mark.parametrize("name", PUBLIC)
def test_the_examples_in_the_docstrings_run(name, monkeypatch):
    monkeypatch.chdir(SCRIPTS)
    finder = doctest.DocTestFinder(recurse=False)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(getattr(dynroute, name), name, globs={"dynroute": dynroute, "np": np})
    examples = sum(len(t.examples) for t in tests)
    assert examples > 0, f"{name}: no example found"
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"


def stub_names():
    stub = pathlib.Path(_dynroute.__file__).with_name("_dynroute.pyi")
    tree = ast.parse(stub.read_text())
    names, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names.add(node.name)
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            members[node.name] |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        elif isinstance(node, ast.FunctionDef):
            names.add(node.name)
    return names, members


def test_the_stubs_name_what_the_module_defines():
    names, members = stub_names()
    assert names == set(PUBLIC)
    for cls, declared in members.items():
        obj = getattr(dynroute, cls)
        if issubclass(obj, BaseException):
            continue
        defined = {m for m in vars(obj) if not m.startswith("_")}
        defined |= {"__len__"} & set(vars(obj))
        declared = {m for m in declared if not m.startswith("_") or m == "__len__"}
        # Subclasses (SumoNet) declare only what they add.
        assert declared == defined, f"{cls}: stub {sorted(declared)} vs module {sorted(defined)}"


def test_help_shows_each_names_own_text():
    for name in PUBLIC:
        obj = getattr(dynroute, name)
        text = " ".join(pydoc.render_doc(obj, renderer=pydoc.plaintext).split())
        first = inspect.getdoc(obj).strip().splitlines()[0]
        assert " ".join(first.split()) in text, f"help({name}) lacks its docstring"


def test_version_is_the_projects():
    header = (SCRIPTS.parent.parent / "include" / "dynroute" / "version.hpp").read_text()
    parts = [line.split()[-1] for line in header.splitlines()
             if line.startswith("#define DYNROUTE_VERSION_") and line.split()[1][-5:] in
             ("MAJOR", "MINOR", "PATCH")]
    assert dynroute.__version__ == ".".join(parts)
    assert os.path.basename(_dynroute.__file__).startswith("_dynroute")


def test_the_sumo_modules_docstrings_and_examples():
    import dynroute.sumo as sumo

    assert sumo.__all__ == ["Navigator"]
    for name, member in vars(sumo.Navigator).items():
        if not name.startswith("_"):
            assert (inspect.getdoc(member) or "").strip(), f"Navigator.{name} has no docstring"
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for t in finder.find(sumo, "dynroute.sumo", globs={"dynroute": dynroute}):
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0 and result.failed == 0
