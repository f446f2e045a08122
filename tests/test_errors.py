"""The public exceptions and warnings (hydrofem.errors): exported, documented, really raised."""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import hydrofem
from hydrofem import errors
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.study.case import load_case, parse_case
from hydrofem.testing import SyntheticSqueezeFilmFactory

CLASSES = [getattr(errors, name) for name in errors.__all__]


@pytest.mark.parametrize("cls", CLASSES, ids=errors.__all__)
def test_every_class_is_exported_by_hydrofem_and_documented(cls):
    assert getattr(hydrofem, cls.__name__) is cls
    assert cls.__name__ in hydrofem.__all__
    assert cls.__module__ == "hydrofem.errors"
    assert issubclass(cls, Exception)
    doc = inspect.getdoc(cls)
    assert doc and ("Raised" in doc or "Warned" in doc), cls  # says when
    # a refinement of the built-in it replaced (ValueError, UserWarning, ...), not of bare
    # Exception or Warning: earlier except clauses and warning filters still match
    assert all(base.__module__ == "builtins" for base in cls.__bases__), cls
    assert not {Exception, Warning} & set(cls.__bases__), cls


def test_errors_module_holds_every_public_exception_and_warning():
    # every exception or warning class a hydrofem module defines is one of hydrofem.errors
    # (except the command line's own, which never reach a library user)
    defined = set()
    for info in pkgutil.walk_packages(hydrofem.__path__, "hydrofem."):
        if info.name.startswith("hydrofem.cli"):
            continue
        try:
            module = importlib.import_module(info.name)
        except ImportError:  # NGSolve absent: hydrofem.fem's meshing modules
            continue
        for value in vars(module).values():
            if (isinstance(value, type) and issubclass(value, Exception)
                    and value.__module__ == info.name):
                defined.add(f"{info.name}.{value.__name__}")
    assert defined == {f"hydrofem.errors.{name}" for name in errors.__all__}


def test_errors_is_the_lowest_layer():
    # it imports nothing of hydrofem (nor anything but __future__): every layer can raise its
    # classes (lint-imports checks the same as a contract)
    tree = ast.parse(Path(errors.__file__).read_text())
    imported = [node for node in ast.walk(tree) if isinstance(node, ast.Import | ast.ImportFrom)]
    assert all(isinstance(n, ast.ImportFrom) and n.module == "__future__" for n in imported)


def test_geometry_error_from_a_mesh_that_cannot_be_built():
    pytest.importorskip("ngsolve")
    from hydrofem.fem import Box, FEMModel, Rectangle

    model = FEMModel(Rectangle(0.9e-6, 93e-9), Box(10e-6, 10.0), order=2)  # no Case checks
    with pytest.raises(errors.GeometryError, match="could not be built"):
        model.gamma(np.array([1.0]))


def test_case_error_from_a_bad_case_file(tmp_path):
    with pytest.raises(errors.CaseError, match="not found"):
        load_case(tmp_path / "missing.toml")
    with pytest.raises(errors.CaseError, match="missing required section"):
        parse_case({}, source="empty.toml")


def test_continuum_warning_from_a_rarefied_gap():
    case = load_case("paper-air").with_parameters(floor_gap=50e-9, n_modes=2, x0=0.25)
    with pytest.warns(errors.ContinuumWarning, match="floor gap 0.05 um"):
        hydrofem.solve(case, outputs=("peaks",), cache=False,
                       execution=hydrofem.Execution(workers=1, progress=False),
                       model_factory=SyntheticSqueezeFilmFactory())


class _OtherWidth:
    """Sader's blade, claiming a section twice the beam's width."""

    def __init__(self, width):
        self.width = width

    def gamma(self, reynolds):
        return SaderBlade().gamma(reynolds)


def test_width_mismatch_warning_is_a_user_warning():
    case = load_case("paper-air")
    with pytest.warns(errors.WidthMismatchWarning, match="width") as rec:
        hydrofem.noise_spectrum(case.beam, case.fluid, _OtherWidth(2 * case.beam.width), 0.25,
                                [1e6, 2e6], n_modes=3)
    assert len(rec) == 1 and issubclass(rec[0].category, UserWarning)
    with warnings.catch_warnings():  # the class filters it, and only it
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", errors.WidthMismatchWarning)
        hydrofem.noise_spectrum(case.beam, case.fluid, _OtherWidth(2 * case.beam.width), 0.25,
                                [1e6, 2e6], n_modes=3)
