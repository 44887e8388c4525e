"""The package documents itself: every public name has a type stub and a docstring, so that an
editor completes and documents every call."""

import ast
import inspect
from pathlib import Path

import furuta


def stub_names():
    tree = ast.parse((Path(furuta.__file__).parent / "__init__.pyi").read_text())
    return {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}


def test_every_public_name_has_a_stub_and_a_docstring():
    stubs = stub_names()
    for name in furuta.__all__:
        if name == "__version__":
            continue
        assert name in stubs, name
        assert inspect.getdoc(getattr(furuta, name)), name


def test_the_stubs_ship_with_the_package():
    folder = Path(furuta.__file__).parent
    assert (folder / "py.typed").is_file() and (folder / "__init__.pyi").is_file()


def test_the_methods_have_docstrings():
    for cls in [furuta.Log, furuta.Rig, furuta.Fit]:
        for name, member in vars(cls).items():
            if not name.startswith("_") and callable(getattr(member, "__get__", None)):
                assert inspect.getdoc(member), f"{cls.__name__}.{name}"
