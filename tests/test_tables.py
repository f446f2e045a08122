"""Tests of hydrofem.tables (GammaTable, its builds and its disk cache); no FEM needed.

The "solver" is a synthetic, picklable bounded-box model with exactly known asymptotics:

    Gamma(Re) = A + b1 coth(q h1) / q + b2 coth(q h2) / q + g3 / (q^2 + kappa),   q^2 = -i Re,

with h1 = 2 floor_gap / width and h2 = 2 wall_gap / width. The coth terms are the exact
shear-wave (Couette) response of a wall at distance h (in half-widths): analytic in q^2 near 0
with a simple pole, i.e. finite Stokes drag, and ~1/q at large q (boundary layer). Hence

* Re -> 0:   Gamma' -> A + (b1 h1 + b2 h2)/3 + g3/kappa,   Gamma'' Re -> b1/h1 + b2/h2;
* Re -> inf: Gamma -> A + (b1 + b2)(1 + i)/sqrt(2 Re) + O(1/Re).
"""

from __future__ import annotations

import importlib.util
import os
import pickle
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from scipy import special

from hydrofem.tables import (
    ExtrapolationRange,
    GammaTable,
    GammaTableModel,
    SectionInfo,
    reynolds_grid,
    store,
)
from hydrofem.tables.build import GapPlan
from hydrofem.utils.parallel import Backend

WIDTH, THICKNESS, WALL = 1e-6, 1e-7, 3e-6
GAPS = np.array([0.5e-6, 1e-6, 2e-6, 4e-6])
B1, B2, G3, KAPPA = 1.0, 0.5, 0.8, 3.0


# --------------------------------------------------------------------------------------------
# synthetic bounded-box "solver" (module level: picklable for the process pool)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Rectangle:
    width: float
    thickness: float


def _coth_over_q(q2: np.ndarray, h: float) -> np.ndarray:
    """coth(q h) / q for q = sqrt(q2), Re q > 0, accurate also for tiny |q h|."""
    q = np.sqrt(q2)
    z = q * h
    out = np.empty_like(q)
    s = np.abs(z) < 0.1
    z2 = q2[s] * h * h
    out[s] = 1 / (h * q2[s]) + h * (1 / 3 - z2 * (1 / 45 - z2 * (2 / 945 - z2 / 4725)))
    e = np.exp(-2 * z[~s])
    out[~s] = (1 + e) / (1 - e) / q[~s]
    return out


def exact_gamma(reynolds, floor_gap, width=WIDTH, wall_gap=WALL, order=3):
    re = np.atleast_1d(np.asarray(reynolds, dtype=float))
    q2 = -1j * re
    h1, h2 = 2 * floor_gap / width, 2 * wall_gap / width
    a = 1.0 + 0.3 * width / floor_gap + 1e-3 / order
    return a + B1 * _coth_over_q(q2, h1) + B2 * _coth_over_q(q2, h2) + G3 / (q2 + KAPPA)


def exact_limits(floor_gap, width=WIDTH, wall_gap=WALL, order=3):
    """(lim Gamma', lim Gamma'' Re) at Re -> 0 and (A, B) at Re -> inf."""
    h1, h2 = 2 * floor_gap / width, 2 * wall_gap / width
    a = 1.0 + 0.3 * width / floor_gap + 1e-3 / order
    return a + (B1 * h1 + B2 * h2) / 3 + G3 / KAPPA, B1 / h1 + B2 / h2, a, (B1 + B2) / np.sqrt(2)


class ChannelBoxModel:
    def __init__(self, section, box, order=3, **_):
        self.width, self.wall, self.floor, self.order = (section.width, box.wall_gap,
                                                         box.floor_gap, order)

    def gamma(self, reynolds):
        return exact_gamma(reynolds, self.floor, self.width, self.wall, self.order)


@dataclass(frozen=True)
class CountingFactory:
    """Model factory appending one line per model construction to ``log`` (works across
    processes)."""

    log: str

    def __call__(self, section, box, **disc):
        with open(self.log, "a") as fh:
            fh.write(f"{box.floor_gap!r}\n")
        return ChannelBoxModel(section, box, **disc)

    def calls(self) -> int:
        return len(Path(self.log).read_text().splitlines()) if os.path.exists(self.log) else 0


class NegativeDampingModel(ChannelBoxModel):
    def gamma(self, reynolds):
        g = super().gamma(reynolds)
        return g.real - 1j * g.imag


class FailAtGap(ChannelBoxModel):
    """Raises a TypeError when built for the floor gap GAPS[1]."""

    def __init__(self, section, box, **disc):
        if box.floor_gap == GAPS[1]:
            raise TypeError(f"no model at floor_gap={box.floor_gap!r}")
        super().__init__(section, box, **disc)


class WarningModel(ChannelBoxModel):
    """Warns on every solve, like an under-resolved FEM mesh at high Re."""

    def gamma(self, reynolds):
        warnings.warn(f"under-resolved at Re = {float(np.max(reynolds)):.3g}", RuntimeWarning,
                      stacklevel=2)
        return super().gamma(reynolds)


def unbounded_cylinder(reynolds):
    """Sader's Gamma_c (unbounded fluid): a smooth stand-in for interpolation only."""
    k = np.sqrt(-1j * np.asarray(reynolds, dtype=float))
    return 1 + 4 * special.kve(1, k) / (k * special.kve(0, k))


def build(gaps=GAPS, reynolds=None, **kw):
    kw.setdefault("workers", 1)
    kw.setdefault("cache", False)
    kw.setdefault("progress", False)
    kw.setdefault("model_factory", ChannelBoxModel)
    re = reynolds_grid(1e-3, 1e3, 40, "log") if reynolds is None else reynolds
    return GammaTable.build(Rectangle(WIDTH, THICKNESS), WALL, gaps, re, order=3, **kw)


@pytest.fixture(scope="module")
def table():
    return build()


@pytest.fixture()
def cache_dir(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(d))
    return d


def rel(a, b):
    return np.abs(np.asarray(a) / np.asarray(b) - 1)


# --------------------------------------------------------------------------------------------
# grid helper
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["chebyshev", "log"])
def test_reynolds_grid(kind):
    g = reynolds_grid(1e-3, 1e3, 40, kind)
    assert g.size == 40 and g[0] == 1e-3 and g[-1] == 1e3
    assert np.all(np.diff(g) > 0)
    if kind == "chebyshev":  # clustered at both ends
        d = np.diff(np.log(g))
        assert d[0] < d[20] / 10 and d[-1] < d[20] / 10


@pytest.mark.parametrize("args, name", [((0, 1, 10), "re_min"), ((1, -1, 10), "re_max"),
                                        ((1, 1, 10), "re_min"), ((1, 2, 1), "n")])
def test_reynolds_grid_bad(args, name):
    with pytest.raises(ValueError, match=name):
        reynolds_grid(*args)
    with pytest.raises(ValueError, match="kind"):
        reynolds_grid(1, 2, 5, kind="linear")


# --------------------------------------------------------------------------------------------
# interpolation
# --------------------------------------------------------------------------------------------
def test_interpolation_in_re_on_grid_gaps(table):
    # 40 log-spaced nodes over 6 decades: h = ln(1e6)/39 = 0.35 in ln Re; the not-a-knot cubic
    # spline of ln Gamma has O(h^4) error, measured max 6e-5 on this function: tolerance 2e-4.
    x = np.log(table.reynolds)
    mid = np.exp(0.5 * (x[1:] + x[:-1]))
    fine = np.exp(np.linspace(x[0], x[-1], 2001))
    for g in GAPS:
        for re in (mid, fine):
            got, want = table.gamma(re, g), exact_gamma(re, g)
            assert rel(got.real, want.real).max() < 2e-4
            assert rel(got.imag, want.imag).max() < 2e-4
        np.testing.assert_allclose(table.gamma(table.reynolds, g), exact_gamma(table.reynolds, g),
                                   rtol=1e-14)


def test_interpolation_between_floor_gaps():
    # Cubic spline in ln(gap) of ln Gamma at every Re node. The gap dependence has structure
    # (the shear-wave transitions move with the gap), so accuracy depends on the gap spacing:
    # measured max errors at the log-midpoints, gaps 0.5-4 um, are 4.7e-2 (4 gaps, factor 2),
    # 6.8e-3 (7 gaps, factor 1.41) and 4.6e-4 (13 gaps, factor 1.19), i.e. ~O(h^4).
    # Tolerances: 1e-3 for 13 gaps, and a convergence factor > 8 from 7 to 13 gaps.
    re = np.geomspace(1e-3, 1e3, 301)
    errors = []
    for n in (7, 13):
        gaps = np.geomspace(0.5e-6, 4e-6, n)
        t = build(gaps=gaps)
        err = 0.0
        for g in np.sqrt(gaps[1:] * gaps[:-1]):
            got, want = t.gamma(re, g), exact_gamma(re, g)
            err = max(err, rel(got.real, want.real).max(), rel(got.imag, want.imag).max())
        errors.append(err)
    assert errors[1] < 1e-3
    assert errors[0] / errors[1] > 8


def test_gap_interpolation_degree_with_few_gaps():
    re = np.geomspace(1e-3, 1e3, 101)
    for gaps in (GAPS[:2], GAPS[:3]):  # linear, quadratic in ln(gap)
        t = build(gaps=gaps)
        g = np.sqrt(gaps[0] * gaps[1])
        assert rel(t.gamma(re, g).imag, exact_gamma(re, g).imag).max() < 0.1  # measured 5.7e-2
    single = build(gaps=GAPS[:1])
    np.testing.assert_array_equal(single.gamma(re, GAPS[0]), single.at_floor_gap(GAPS[0]).gamma(re))
    with pytest.raises(ValueError, match="floor_gap"):
        single.gamma(1.0, GAPS[0] * 1.01)


def test_interpolant_monotone_where_exact_is(table):
    """No spline overshoot: where exact Gamma'' decreases monotonically, so does the table."""
    re = np.geomspace(1e-3, 1e3, 4001)
    for g in GAPS:
        exact = exact_gamma(re, g).imag
        got = table.gamma(re, g).imag
        assert np.all(np.diff(exact) < 0)
        assert np.all(np.diff(got) < 0)


def test_interpolation_of_smooth_unbounded_standin():
    re = reynolds_grid(1e-3, 1e3, 40, "log")
    vals = unbounded_cylinder(re)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # unbounded fluid: no bounded-box low-Re asymptote
        m = GammaTableModel(1e-6, re, vals, WALL, SectionInfo.from_section(Rectangle(1e-6, 1e-6)))
    fine = np.geomspace(1e-3, 1e3, 2001)
    assert rel(m.gamma(fine), unbounded_cylinder(fine)).max() < 1e-4


def test_broadcasting(table):
    re = np.geomspace(1e-2, 1e2, 7)
    out = table.gamma(re[:, None], GAPS[None, :])
    assert out.shape == (7, 4) and out.dtype == complex
    for j, g in enumerate(GAPS):
        np.testing.assert_array_equal(out[:, j], table.at_floor_gap(g).gamma(re))
    assert np.isscalar(table.gamma(1.0, GAPS[1])) and table.gamma([1.0], GAPS[1]).shape == (1,)


# --------------------------------------------------------------------------------------------
# extrapolation
# --------------------------------------------------------------------------------------------
def test_low_re_limits(table):
    for g in GAPS:
        c0, d0, _, _ = exact_limits(g)
        m = table.at_floor_gap(g)
        tiny = np.array([2e-11, 1e-10, 1e-8, 1e-6])
        gam = m.gamma(tiny)
        # Gamma' -> const and Gamma'' Re -> const (finite Stokes drag) ...
        assert rel(gam.real, gam.real[0]).max() < 1e-6
        assert rel(gam.imag * tiny, gam.imag[0] * tiny[0]).max() < 1e-6
        # ... and the constants are the exact ones (measured error < 2e-6)
        assert rel(m.low_re_asymptote.c0, c0) < 1e-5
        assert rel(m.low_re_asymptote.d0, d0) < 1e-5
        assert rel(gam, exact_gamma(tiny, g)).max() < 1e-5


def test_high_re_limits(table):
    for g in GAPS:
        _, _, a, b = exact_limits(g)
        m = table.at_floor_gap(g)
        hi = m.high_re_asymptote
        assert rel(hi.a, a) < 1e-4 and rel(hi.b, b) < 1e-4  # measured < 2.5e-5
        re = np.array([1e4, 1e5, 1e6, 1e7])
        dev = np.abs((m.gamma(re) - hi.a) * np.sqrt(re) - hi.b * (1 + 1j))
        assert np.all(np.diff(dev) < 0) and dev[-1] < 1e-3 * hi.b  # -> B (1 + i)
        assert rel(m.gamma(re), exact_gamma(re, g)).max() < 1e-4


@pytest.mark.parametrize("edge", ["low", "high"])
def test_continuity_at_grid_edges(table, edge):
    for g in GAPS:
        m = table.at_floor_gap(g)
        r0 = m.reynolds[0] if edge == "low" else m.reynolds[-1]
        eps = 1e-7
        below, at, above = m.gamma(np.array([r0 * (1 - eps), r0, r0 * (1 + eps)]))
        assert abs(above - below) < 1e-6 * abs(at)  # C0: jump << the first-order change
        # C1: the log-slopes on both sides agree
        d = 1e-4
        inner = m.gamma(np.array([r0 * (1 - 2 * d), r0 * (1 - d), r0, r0 * (1 + d),
                                  r0 * (1 + 2 * d)]))
        left = np.log(inner[2] / inner[0]) / np.log(1 / (1 - 2 * d))
        right = np.log(inner[4] / inner[2]) / np.log(1 + 2 * d)
        assert abs(left - right) < 1e-3


def test_extrapolation_safety_range(table):
    m = table.at_floor_gap(GAPS[1])
    lo, hi = m.reynolds_range
    assert lo == pytest.approx(1e-11) and hi == pytest.approx(1e7)
    m.gamma(np.array([lo, hi]))
    for bad in (lo / 2, hi * 2):
        with pytest.raises(ValueError, match=r"reynolds.*\[1e-11, 1e\+07\]"):
            m.gamma(bad)
        with pytest.raises(ValueError, match="reynolds"):
            table.gamma(bad, GAPS[1])
    wide = table.with_extrapolation(1e-12, 1e6)
    assert wide.at_floor_gap(GAPS[1]).reynolds_range == pytest.approx((1e-15, 1e9))
    with pytest.raises(ValueError, match="low_factor"):
        ExtrapolationRange(2.0, 10.0)


# --------------------------------------------------------------------------------------------
# the model object, persistence
# --------------------------------------------------------------------------------------------
def test_model_object_picklable_with_repr(table):
    m = table.at_floor_gap(1.5e-6)
    assert "floor_gap=1.5e-06 m" in repr(m)
    m2 = pickle.loads(pickle.dumps(m))
    re = np.geomspace(1e-9, 1e5, 50)
    np.testing.assert_array_equal(m2.gamma(re), m.gamma(re))
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(table)).gamma(re, 1.5e-6),
                                  table.gamma(re, 1.5e-6))


@pytest.mark.parametrize("suffix", [".nc", ".npz"])
def test_save_load_roundtrip(table, tmp_path, suffix):
    path = table.save(tmp_path / f"t{suffix}")
    loaded = GammaTable.load(path)
    for name in ("reynolds", "floor_gaps", "values"):
        a, b = getattr(table, name), getattr(loaded, name)
        assert a.dtype == b.dtype and np.array_equal(a, b)
        assert a.tobytes() == b.tobytes()  # bit for bit
    assert loaded.metadata == table.metadata
    md = loaded.metadata
    assert md["section"]["kind"] == "rectangle"
    assert md["section"]["params"] == {"width": WIDTH, "thickness": THICKNESS}
    assert md["thickness_over_width"] == pytest.approx(0.1)
    assert md["wall_gap_over_width"] == pytest.approx(3.0)
    assert md["discretisation"] == {"order": 3}
    np.testing.assert_allclose(loaded.floor_gap_over_width, GAPS / WIDTH)
    re = np.geomspace(1e-10, 1e6, 40)
    np.testing.assert_array_equal(loaded.gamma(re, 1.5e-6), table.gamma(re, 1.5e-6))
    with pytest.raises(ValueError, match="path"):
        table.save(tmp_path / "t.txt")


def test_netcdf_is_self_describing(table, tmp_path):
    import xarray as xr

    from hydrofem.utils.io import NETCDF_ENGINE

    path = table.save(tmp_path / "t.nc")
    with xr.open_dataset(path, engine=NETCDF_ENGINE) as ds:
        assert ds["gamma_imag"].dims == ("floor_gap", "reynolds")
        assert ds.attrs["section_type"] == "rectangle"
        assert ds.attrs["wall_gap_m"] == WALL
        assert "fluid-independent" in ds.attrs["description"]
        np.testing.assert_allclose(ds["floor_gap_over_width"], GAPS / WIDTH)


# --------------------------------------------------------------------------------------------
# cache
# --------------------------------------------------------------------------------------------
def test_cache_dir_env_honoured(cache_dir, tmp_path):
    assert store.cache_dir() == cache_dir and cache_dir.is_dir()
    f = CountingFactory(str(tmp_path / "calls.log"))
    build(cache=True, model_factory=f)
    names = sorted(p.name for p in cache_dir.iterdir())
    assert len(names) == len(GAPS) and all(n.endswith(".nc") for n in names)
    assert names[0].startswith("gamma_rectangle_b1um_h100nm_wall3um_floor1um_re1e-3-1e3x40_p3_")


def test_cache_hit_does_not_call_factory(cache_dir, tmp_path):
    f = CountingFactory(str(tmp_path / "calls.log"))
    t1 = build(cache=True, model_factory=f)
    assert f.calls() == len(GAPS)
    t2 = build(cache=True, model_factory=f)
    assert f.calls() == len(GAPS)  # not called again (the hit's speed: benchmark_tables.py)
    assert np.array_equal(t1.values, t2.values)
    # adding a floor gap reuses the cached ones: one new model only
    build(gaps=np.append(GAPS, 8e-6), cache=True, model_factory=f)
    assert f.calls() == len(GAPS) + 1


def test_cache_key_changes_with_every_parameter(monkeypatch):
    sec, re = Rectangle(WIDTH, THICKNESS), reynolds_grid(1e-3, 1e3, 40, "log")

    def path(section=sec, wall=WALL, gaps=GAPS[:1], reynolds=re, factory=ChannelBoxModel,
             **disc):
        disc = disc or {"order": 3}
        return GapPlan.create(section, wall, gaps, reynolds, factory, disc).cache_path(0).name

    base = path()
    re2 = re.copy()
    re2[17] *= 1 + 1e-12
    variants = [
        path(section=Rectangle(WIDTH * 1.001, THICKNESS)),
        path(section=Rectangle(WIDTH, THICKNESS * 1.001)),
        path(wall=WALL * 1.001),
        path(gaps=GAPS[:1] * 1.001),
        path(reynolds=re2),
        path(reynolds=re[:-1]),
        path(order=4),
        path(order=3, maxh=0.1),
        path(factory=NegativeDampingModel),
        path(factory=CountingFactory("a")),
    ]
    monkeypatch.setattr(store, "SOLVER_VERSION", store.SOLVER_VERSION + 1)
    variants.append(path())
    keys = [base[-15:-3]] + [v[-15:-3] for v in variants]
    assert len(set(keys)) == len(keys)
    assert path.__defaults__ is not None  # deterministic: same inputs, same name
    monkeypatch.undo()
    assert path() == base


def test_corrupt_cache_file_rebuilt_with_warning(cache_dir, tmp_path):
    f = CountingFactory(str(tmp_path / "calls.log"))
    t1 = build(gaps=GAPS[:2], cache=True, model_factory=f)
    victim = sorted(cache_dir.iterdir())[0]
    victim.write_bytes(b"not a netCDF file")
    with pytest.warns(UserWarning, match="unreadable hydrofem cache file"):
        t2 = build(gaps=GAPS[:2], cache=True, model_factory=f)
    assert f.calls() == 3  # only the corrupt gap was recomputed
    assert np.array_equal(t1.values, t2.values)
    GammaTable.load(victim)  # rewritten, valid again
    assert not [p for p in cache_dir.iterdir() if p.name.startswith(".")]  # no temp leftovers


def test_labels():  # canonical_json: tests/test_io.py
    assert store.format_length(9.3e-8) == "93nm" and store.format_length(1e-5) == "10um"
    assert store.format_number(1e-3) == "1e-3" and store.format_number(40.0) == "40"
    assert store.format_number(1e3) == "1e3" and store.format_number(2.5e-7) == "2.5e-7"


# --------------------------------------------------------------------------------------------
# parallel
# --------------------------------------------------------------------------------------------
def test_parallel_equals_serial(table):
    re = reynolds_grid(1e-3, 1e3, 40, "log")
    one_gap = build(gaps=GAPS[1:2], workers=2)  # one gap, two Re chunks
    np.testing.assert_array_equal(one_gap.values[0], table.values[1])
    par = build(workers=2, progress=True)
    np.testing.assert_array_equal(par.values, table.values)
    np.testing.assert_array_equal(par.reynolds, re)


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                    reason="dask.distributed is not installed")
def test_build_on_dask_local_equals_serial(table):
    t = build(gaps=GAPS[:2], workers=None, backend=Backend("dask-local", workers=2))
    np.testing.assert_array_equal(t.values, table.values[:2])


@pytest.mark.parametrize("workers", [1, 2])
def test_build_gaps_collects_failures_and_build_raises_the_original(table, workers):
    result = GammaTable.build_gaps(Rectangle(WIDTH, THICKNESS), WALL, GAPS, table.reynolds,
                        workers=workers, cache=False, progress=False, model_factory=FailAtGap,
                        discretisation={"order": 3})
    np.testing.assert_array_equal(result.table.floor_gaps, GAPS[[0, 2, 3]])
    np.testing.assert_array_equal(result.table.values, table.values[[0, 2, 3]])
    assert list(result.failures) == [GAPS[1]]
    assert result.failures[GAPS[1]].startswith("TypeError: no model at floor_gap")
    assert isinstance(result.exceptions[GAPS[1]], TypeError)
    assert sorted(result.seconds) == sorted(result.cpu_seconds) == sorted(GAPS)
    assert all(s >= 0 for s in result.seconds.values())
    with pytest.raises(TypeError, match="no model at floor_gap"):
        build(model_factory=FailAtGap, workers=workers)


def test_build_options_and_model_width(table):
    with pytest.raises(ValueError, match="at most one of workers, backend"):
        build(workers=2, backend=Backend("serial"))
    with pytest.raises(ValueError, match="backend"):
        build(workers=None, backend="dask")
    assert table.at_floor_gap(GAPS[0]).width == WIDTH == table.section.width


# --------------------------------------------------------------------------------------------
# bad inputs
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"gaps": [1e-6, -1e-6]}, "floor_gaps"),
        ({"gaps": [1e-6, 1e-6]}, "floor_gaps"),
        ({"gaps": [0.0]}, "floor_gaps"),
        ({"reynolds": [1e-3, 0.0, 1.0, 2.0]}, "reynolds"),
        ({"reynolds": [1e-3, np.nan, 1.0, 2.0]}, "reynolds"),
        ({"reynolds": [1.0, 2.0, 3.0]}, "reynolds"),
        ({"workers": 0}, "workers"),
    ],
)
def test_build_bad_inputs(kwargs, name):
    with pytest.raises(ValueError, match=name):
        build(**kwargs)


def test_build_bad_wall_gap_and_solver_output():
    with pytest.raises(ValueError, match="wall_gap"):
        GammaTable.build(Rectangle(WIDTH, THICKNESS), -1.0, GAPS, [1, 2, 3, 4],
                         workers=1, cache=False, progress=False, model_factory=ChannelBoxModel)
    with pytest.raises(ValueError, match="Gamma''.*floor_gap"):
        build(model_factory=NegativeDampingModel)


def test_evaluation_bad_inputs(table):
    with pytest.raises(ValueError, match=r"floor_gap.*\[5e-07, 4e-06\] m"):
        table.gamma(1.0, 5e-6)
    with pytest.raises(ValueError, match="floor_gap"):
        table.at_floor_gap(1e-7)
    with pytest.raises(ValueError, match="floor_gap"):
        table.gamma(1.0, -1e-6)
    with pytest.raises(ValueError, match="reynolds"):
        table.gamma([1.0, -1.0], 1e-6)
    with pytest.raises(ValueError, match="reynolds"):
        table.at_floor_gap(1e-6).gamma(0.0)


def test_chebyshev_grid_extrapolates_more_accurately():
    t = build(gaps=GAPS[1:3], reynolds=reynolds_grid(1e-3, 1e3, 40, "chebyshev"))
    for g in GAPS[1:3]:
        c0, d0, a, b = exact_limits(g)
        m = t.at_floor_gap(g)
        lo, hi = m.low_re_asymptote, m.high_re_asymptote
        # measured: c0, d0 to 5e-10, A, B to 2e-6 (log grid: 2e-6 and 2.5e-5)
        assert max(rel(lo.c0, c0), rel(lo.d0, d0)) < 1e-8
        assert max(rel(hi.a, a), rel(hi.b, b)) < 1e-5


@pytest.mark.parametrize("workers", [1, 2])
def test_solver_warnings_reported_once_per_table(workers):
    # Issue 3: a mesh that cannot resolve the Stokes layer warns once per table, not per point,
    # also when the solves run in worker processes (whose warnings would otherwise be lost).
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        build(gaps=GAPS[:2], reynolds=reynolds_grid(1.0, 1e3, 6), workers=workers,
              model_factory=WarningModel)
    runtime = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    assert len(runtime) == 1
    assert "11 similar warning(s) not shown" in str(runtime[0].message)
