"""Several studies' Gamma tables solved in one pool (hydrofem.tables.prefetch)."""

import numpy as np
import pytest

from hydrofem.fem.geometry import Rectangle
from hydrofem.tables import AxialGammaTable, GammaTable, TableRequest, prefetch, reynolds_grid
from hydrofem.testing import SyntheticSqueezeFilmFactory

B = 1e-6
SECTION = Rectangle(B, 0.1 * B)
RE = reynolds_grid(1e-2, 1e2, 12)
KAPPAS = np.array([0.0, 0.5, 1.0, 2.0])
GAPS = (1e-6, 3e-6)
CALLS: list = []


class CountingFactory(SyntheticSqueezeFilmFactory):
    """The synthetic factory, recording each model it makes (serial backend: one process)."""

    def __call__(self, section, box, **discretisation):
        CALLS.append(box.floor_gap)
        return super().__call__(section, box, **discretisation)


def _builds(factory):
    common = dict(workers=1, progress=False, model_factory=factory, discretisation={})
    return (GammaTable.build_gaps(SECTION, 5 * B, GAPS, RE, **common),
            AxialGammaTable.build_gaps(SECTION, 5 * B, GAPS, RE, KAPPAS, **common))


def test_prefetched_tables_are_the_builds_own(tmp_path, monkeypatch):
    factory = CountingFactory(axial=1.0)
    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path / "plain"))
    plain = _builds(factory)
    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path / "prefetched"))
    requests = [TableRequest(SECTION, 5 * B, GAPS, RE, {}),
                TableRequest(SECTION, 5 * B, GAPS, RE, {}, KAPPAS)]
    CALLS.clear()
    # 2 gaps x (2D + axial): the axial kappa = 0 row is the 2D table itself, written once
    assert prefetch(requests, workers=1, progress=False, model_factory=factory) == 4
    assert sorted(CALLS) == sorted(2 * list(GAPS))  # one model per task
    CALLS.clear()
    fetched = _builds(factory)
    assert CALLS == []  # every table read from the cache
    for a, b in zip(plain, fetched, strict=True):
        np.testing.assert_array_equal(a.table.values, b.table.values)
        assert a.failures == b.failures == {}
    assert prefetch(requests, workers=1, progress=False, model_factory=factory) == 0


def test_a_failing_gap_is_left_to_its_study(tmp_path, monkeypatch):
    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path))
    factory = SyntheticSqueezeFilmFactory(axial=1.0, fail_gaps=(GAPS[0],))
    requests = [TableRequest(SECTION, 5 * B, GAPS, RE, {}, KAPPAS)]
    assert prefetch(requests, workers=1, progress=False, model_factory=factory) == 2
    two_d, axial = _builds(factory)
    for result in (two_d, axial):  # reported by the study's own build, as without prefetch
        assert list(result.failures) == [GAPS[0]]
        assert "synthetic failure" in result.failures[GAPS[0]]
        np.testing.assert_array_equal(result.table.floor_gaps, [GAPS[1]])


def test_bad_request():
    with pytest.raises(ValueError, match="floor_gaps"):
        prefetch([TableRequest(SECTION, 5 * B, (-1e-6,), RE, {})], workers=1, progress=False)
    with pytest.raises(ValueError, match="axial_wavenumbers"):
        prefetch([TableRequest(SECTION, 5 * B, GAPS, RE, {}, np.array([0.0, -1.0]))],
                 workers=1, progress=False)
    with pytest.raises(ValueError, match="workers"):
        prefetch([], workers=0, progress=False)
