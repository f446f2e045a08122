"""The keywords grouped into one object keep working for one release.

Each old keyword gives the same result as its new spelling and warns with a
DeprecationWarning that names the new spelling (pointing at the caller's line); old and new
spelling together are a ValueError; a keyword the function never took is a TypeError.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
import xarray as xr

import hydrofem
from hydrofem import AIR, Execution, FitOptions
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.report.paper import PAPER_BEAM
from hydrofem.study.case import Case, FrequencyGrid, Numerics, load_case
from hydrofem.testing import SyntheticSqueezeFilmFactory

SYNTHETIC = SyntheticSqueezeFilmFactory()
QUIET = Execution(workers=1, progress=False)


@pytest.fixture(scope="module")
def case():
    return dataclasses.replace(load_case("paper-air"), n_frequencies=200, n_modes=3,
                               x0=(0.25,), floor_gaps=(2e-6, 10e-6))


def _warns(new_spelling: str):
    """pytest.warns for a DeprecationWarning naming ``new_spelling``, issued at this file."""
    return pytest.warns(DeprecationWarning, match=re.escape(new_spelling))


def _at_this_file(record) -> None:
    deprecations = [w for w in record if issubclass(w.category, DeprecationWarning)]
    assert deprecations and all(w.filename == __file__ for w in deprecations)


# --------------------------------------------------------------------------------------------
# execution= (solve, sweep_floor_gaps, run_case)
# --------------------------------------------------------------------------------------------
def test_solve_old_execution_keywords(case):
    new = hydrofem.solve(case, outputs=("peaks",), execution=QUIET, cache=False,
                         model_factory=SYNTHETIC)
    with _warns("execution=hydrofem.Execution(workers=..., progress=...)") as record:
        old = hydrofem.solve(case, outputs=("peaks",), workers=1, progress=False, cache=False,
                             model_factory=SYNTHETIC)
    _at_this_file(record)
    xr.testing.assert_equal(old, new)
    assert old.attrs["execution_backend"] == new.attrs["execution_backend"]
    with _warns("execution=hydrofem.Execution(progress=..., backend=...)"):
        via_backend = hydrofem.solve(case, outputs=("peaks",), progress=False, cache=False,
                                     backend=QUIET.backend_for(), model_factory=SYNTHETIC)
    xr.testing.assert_equal(via_backend, new)


def test_sweep_and_run_case_old_execution_keywords(case):
    new = hydrofem.sweep_floor_gaps(case, execution=QUIET, cache=False, model_factory=SYNTHETIC)
    with _warns("execution=hydrofem.Execution(workers=..., progress=...)") as record:
        old = hydrofem.sweep_floor_gaps(case, workers=1, progress=False, cache=False,
                                        model_factory=SYNTHETIC)
    _at_this_file(record)
    xr.testing.assert_equal(old, new)
    new = hydrofem.run_case(case, execution=QUIET, cache=False, model_factory=SYNTHETIC)
    with _warns("execution=hydrofem.Execution(progress=..., workers=...)") as record:
        old = hydrofem.run_case(case, progress=False, workers=1, cache=False,
                                model_factory=SYNTHETIC)
    _at_this_file(record)
    xr.testing.assert_equal(old.dataset, new.dataset)


@pytest.mark.parametrize("call", ["solve", "sweep_floor_gaps", "run_case"])
def test_old_and_new_execution_together_is_a_value_error(case, call):
    with pytest.raises(ValueError, match=rf"{call}: give either execution=hydrofem\.Execution"
                                         r"\(workers=\.\.\.\) or the deprecated workers=, not"):
        getattr(hydrofem, call)(case, execution=QUIET, workers=1, model_factory=SYNTHETIC)
    with pytest.raises(TypeError, match="unexpected keyword argument 'worker'"):
        getattr(hydrofem, call)(case, worker=1, model_factory=SYNTHETIC)
    with pytest.raises(ValueError, match="execution must be a hydrofem.Execution"):
        getattr(hydrofem, call)(case, execution=1, model_factory=SYNTHETIC)


@pytest.mark.parametrize("kwargs, match", [
    (dict(workers=2, dask_local=2), "at most one of workers, scheduler, dask_local"),
    (dict(workers=0), "workers must be an integer >= 1"),
    (dict(dask_local=0), "dask_local must be an integer >= 1"),
    (dict(scheduler="localhost"), "tcp://HOST:PORT"),
    (dict(progress="no"), "progress must be True or False"),
    (dict(backend="serial"), "backend must be a hydrofem.utils.parallel.Backend"),
    (dict(backend=hydrofem.utils.parallel.Backend("serial"), workers=1), "either backend"),
])
def test_execution_is_validated(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Execution(**kwargs)


def test_execution_chooses_the_backend():
    from hydrofem.utils.parallel import Backend

    assert Execution(workers=1).backend_for() == Backend("serial")
    assert Execution(workers=4).backend_for(n_tasks=2) == Backend("processes", workers=2)
    assert Execution(dask_local=2).backend_for() == Backend("dask-local", workers=2)
    assert Execution(scheduler="tcp://10.0.0.1:8786").backend_for().address == \
        "tcp://10.0.0.1:8786"
    assert Execution(backend=Backend("serial")).backend_for(n_tasks=8) == Backend("serial")
    assert Execution() == Execution(progress=True) and hash(Execution(workers=2))


# --------------------------------------------------------------------------------------------
# options= (fit_spectrum)
# --------------------------------------------------------------------------------------------
def _spectrum():
    from hydrofem.fit.model import SpectrumModel

    f = np.linspace(2e5, 2.5e7, 600)
    truth = {"tension": PAPER_BEAM.tension, "youngs_modulus": PAPER_BEAM.youngs_modulus,
             "x0": 0.25, "scale": 2.0, "background": 2e-28, "flicker": 0.0,
             "intrinsic_quality_factor": math.inf, "floor_gap": None}
    s = SpectrumModel(PAPER_BEAM, AIR, SaderBlade(), f, 11, 298.0)(truth)
    return f, s * np.random.default_rng(4).gamma(32, 1 / 32, size=f.size)


def test_fit_spectrum_old_option_keywords():
    f, p = _spectrum()
    old_keywords = dict(free=("tension", "scale", "background"), method="wls", block=2,
                        flag_spikes=False, bounds={"tension": (1e-7, 1e-4)},
                        start={"scale": 1.5}, frequency_range=(3e5, 2.4e7), profile=(),
                        bootstrap=3, rng=1, seed_from_peaks=True)
    new = hydrofem.fit_spectrum(f, p, PAPER_BEAM, AIR, SaderBlade(), 0.25, n_averages=32,
                                options=FitOptions(**old_keywords))
    with _warns("options=hydrofem.FitOptions(free=..., method=...") as record:
        old = hydrofem.fit_spectrum(f, p, PAPER_BEAM, AIR, SaderBlade(), 0.25, n_averages=32,
                                    **old_keywords)
    _at_this_file(record)
    assert old.values == new.values and old.errors == new.errors
    np.testing.assert_array_equal(old.mask, new.mask)
    for name in old.free:
        np.testing.assert_array_equal(old.bootstrap[name], new.bootstrap[name])


def test_fit_spectrum_old_and_new_together_is_a_value_error():
    f, p = _spectrum()
    with pytest.raises(ValueError, match=r"fit_spectrum: give either "
                                         r"options=hydrofem\.FitOptions\(method=\.\.\.\) or the "
                                         r"deprecated method=, not both"):
        hydrofem.fit_spectrum(f, p, PAPER_BEAM, AIR, SaderBlade(), 0.25, n_averages=32,
                              options=FitOptions(), method="wls")
    with pytest.raises(TypeError, match="unexpected keyword argument 'frees'"):
        hydrofem.fit_spectrum(f, p, PAPER_BEAM, AIR, SaderBlade(), 0.25, n_averages=32,
                              frees=("tension",))


# --------------------------------------------------------------------------------------------
# frequencies=FrequencyGrid(...), numerics=Numerics(...) (Case.from_parameters)
# --------------------------------------------------------------------------------------------
def _case(**kwargs) -> Case:
    return Case.from_parameters(PAPER_BEAM, AIR, wall_gap=10e-6, x0=0.25, floor_gaps=[2e-6],
                                **kwargs)


def test_from_parameters_old_frequency_keywords():
    with _warns("frequencies=FrequencyGrid(f_min=..., f_max=..., n=...)") as record:
        old = _case(f_min=1e5, f_max=2e7, n_frequencies=300)
    _at_this_file(record)
    assert old == _case(frequencies=FrequencyGrid(1e5, 2e7, 300))
    with _warns("frequencies=FrequencyGrid"):
        assert _case(f_min=2e5) == _case(frequencies=FrequencyGrid(f_min=2e5))


def test_from_parameters_old_numerics_keywords():
    from hydrofem.fem.geometry import Rectangle

    section = Rectangle(PAPER_BEAM.width, PAPER_BEAM.thickness)
    old_keywords = dict(section=section, fem={"order": 3},
                        reynolds={"re_min": 1e-3, "re_max": 1e2, "n": 12}, n_harmonics=32)
    new = _case(hydrodynamics="full", numerics=Numerics(**old_keywords))
    with _warns("numerics=Numerics(section=..., fem=..., reynolds=..., n_harmonics=...)") \
            as record:
        old = _case(hydrodynamics="full", **old_keywords)
    _at_this_file(record)
    assert old == new and dict(old.fem) == {"order": 3} and old.harmonics() == 32
    np.testing.assert_array_equal(old.reynolds_grid(), new.reynolds_grid())


def test_from_parameters_old_source_keyword():
    with _warns("dataclasses.replace(case, source=...)"):
        old = _case(source="lab notebook 3")
    assert old.source == "lab notebook 3"
    assert dataclasses.replace(_case(), source="lab notebook 3").source == old.source


@pytest.mark.parametrize("kwargs, match", [
    (dict(frequencies=FrequencyGrid(1e5, 2e7), f_min=1e5),
     r"give either frequencies=FrequencyGrid\(f_min=\.\.\., f_max=\.\.\., n=\.\.\.\) or the "
     r"deprecated f_min=, not both"),
    (dict(frequencies=[1e5, 1e6], f_max=1e6), "give either frequencies="),
    (dict(numerics=Numerics(), section="circle"),
     r"give either numerics=Numerics\(section=\.\.\.\) or the deprecated section=, not both"),
])
def test_from_parameters_old_and_new_together_is_a_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _case(**kwargs)


def test_from_parameters_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError, match="unexpected keyword argument 'n_freq'"):
        _case(n_freq=100)
