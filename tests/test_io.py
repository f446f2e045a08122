"""Tests of hydrofem.utils.io: atomic files and directories, JSON/CSV writers, netCDF datasets."""

from __future__ import annotations

import json
import os
import stat

import numpy as np
import pytest

from hydrofem.utils import io as hio


@pytest.fixture()
def umask_027():
    old = os.umask(0o027)
    try:
        yield 0o027
    finally:
        os.umask(old)


def mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


# --------------------------------------------------------------------------------------------
# atomic files and directories
# --------------------------------------------------------------------------------------------
def test_atomic_write_has_umask_permissions(tmp_path, umask_027):
    path = hio.atomic_write(tmp_path / "sub" / "a.txt", lambda p: p.write_text("hello"))
    assert path == tmp_path / "sub" / "a.txt" and path.read_text() == "hello"
    assert mode(path) == 0o666 & ~0o027  # not mkstemp's 0o600
    assert [p.name for p in path.parent.iterdir()] == ["a.txt"]


def test_atomic_write_failure_leaves_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "a.nc"
    path.write_text("old")

    def broken(tmp):
        assert tmp.parent == tmp_path and tmp.suffix == ".nc" and tmp.name.startswith(".a.")
        tmp.write_text("half")
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        hio.atomic_write(path, broken)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.nc"]


def test_atomic_output_dir(tmp_path):
    out = tmp_path / "new"
    with hio.atomic_output_dir(out) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".new.tmp-")
        (tmp / "a.txt").write_text("a")
    assert [p.name for p in tmp_path.iterdir()] == ["new"]
    assert (out / "a.txt").read_text() == "a"
    with pytest.raises(RuntimeError):
        with hio.atomic_output_dir(out) as tmp:
            (tmp / "b.txt").write_text("b")
            raise RuntimeError("boom")
    assert [p.name for p in tmp_path.iterdir()] == ["new"]
    assert sorted(p.name for p in out.iterdir()) == [hio.MANIFEST, "a.txt"]
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="not a directory"):
        with hio.atomic_output_dir(tmp_path / "file"):
            pass


def test_atomic_output_dir_permissions_and_merge(tmp_path, umask_027):
    out = tmp_path / "out"
    with hio.atomic_output_dir(out) as tmp:
        (tmp / "a.txt").write_text("1")
    assert mode(out) == 0o777 & ~0o027  # not mkdtemp's 0o700
    (out / "keep.txt").write_text("k")
    with hio.atomic_output_dir(out) as tmp:
        (tmp / "a.txt").write_text("2")
    assert sorted(p.name for p in out.iterdir()) == [hio.MANIFEST, "a.txt", "keep.txt"]
    assert (out / "a.txt").read_text() == "2"
    (out / "sub").mkdir()
    with pytest.raises(ValueError, match="is a directory"):
        with hio.atomic_output_dir(out) as tmp:
            (tmp / "sub").write_text("x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_check_output_path(tmp_path):
    hio.check_output_path(None)
    hio.check_output_path(tmp_path)
    hio.check_output_path(tmp_path / "missing")
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="not a directory"):
        hio.check_output_path(tmp_path / "file")


# --------------------------------------------------------------------------------------------
# JSON and CSV
# --------------------------------------------------------------------------------------------
def test_canonical_json():
    assert hio.canonical_json({"b": (1, 2.5), "a": np.float64(0.1)}) == '{"a":0.1,"b":[1,2.5]}'
    with pytest.raises(ValueError):
        hio.canonical_json({"x": float("nan")})
    assert hio.canonical_json({2: [np.int64(3), np.bool_(True), None, "s"]}) == \
        '{"2":[3,true,null,"s"]}'
    x = 0.1 + 0.2  # repr floats: exact round trip
    assert json.loads(hio.canonical_json([x]))[0] == x


def test_to_jsonable_types():
    data = {
        1: np.arange(3),
        "t": (np.float32(0.5), [np.int16(2)]),
        "b": [True, np.bool_(False)],
        "m": np.array([[1.0, 2.0]]),
        "s": np.str_("x"),
        "n": None,
        "0d": np.array(4.0),
    }
    out = hio.to_jsonable(data)
    assert out == {"1": [0, 1, 2], "t": [0.5, [2]], "b": [True, False], "m": [[1.0, 2.0]],
                   "s": "x", "n": None, "0d": 4.0}
    assert type(out["1"][0]) is int and type(out["t"][0]) is float
    assert type(out["b"][0]) is bool and type(out["b"][1]) is bool
    json.dumps(out, allow_nan=False)


def test_to_jsonable_nonfinite_and_bad_types():
    values = [1.0, float("nan"), np.inf, -np.inf]
    assert hio.to_jsonable(values) == [1.0, None, None, None]
    assert hio.to_jsonable(np.array(values), nonfinite="null") == [1.0, None, None, None]
    with pytest.raises(ValueError, match="non-finite"):
        hio.to_jsonable(values, nonfinite="raise")
    with pytest.raises(ValueError, match="nonfinite"):
        hio.to_jsonable(values, nonfinite="drop")
    for bad in (1 + 2j, np.complex128(1j), object(), {1, 2}):
        with pytest.raises(TypeError):
            hio.to_jsonable({"x": bad})


def test_write_json_and_csv(tmp_path):
    path = hio.write_json(tmp_path / "a.json", {"z": np.float64(np.nan), "a": (1, 2)})
    text = path.read_text(encoding="utf-8")
    assert text == '{\n  "z": null,\n  "a": [\n    1,\n    2\n  ]\n}\n'
    with pytest.raises(TypeError):
        hio.write_json(tmp_path / "b.json", {"x": 1j})
    csv = hio.write_csv(tmp_path / "a.csv", ["f_Hz", "psd"], [(1.0, 2.5), (2, "x")])
    assert csv.read_text(encoding="utf-8").splitlines() == ["f_Hz,psd", "1.0,2.5", "2,x"]


# --------------------------------------------------------------------------------------------
# netCDF
# --------------------------------------------------------------------------------------------
def test_save_and_load_dataset(tmp_path, umask_027):
    import xarray as xr

    ds = xr.Dataset({"g": (("re",), np.array([1.0, 2.0 / 3.0]))}, coords={"re": [0.1, 1.0]},
                    attrs={"title": "t"})
    path = hio.save_dataset(ds, tmp_path / "d.nc")
    assert mode(path) == 0o666 & ~0o027
    loaded = hio.load_dataset(path)
    path.unlink()  # loaded into memory, the file is closed
    xr.testing.assert_identical(loaded, ds)
    assert [p.name for p in tmp_path.iterdir()] == []


def test_a_failed_write_leaves_no_file(tmp_path):
    """xarray refuses an attribute that netCDF cannot store (a dict); the atomic write then
    leaves neither the file nor its temporary behind, and an old file stands."""
    import xarray as xr

    path = hio.save_dataset(xr.Dataset({"g": ("re", [1.0])}), tmp_path / "d.nc")
    bad = xr.Dataset({"g": ("re", [2.0])}, attrs={"nested": {"a": 1}})
    with pytest.raises(Exception):  # noqa: B017 - xarray's own error, whatever its type
        hio.save_dataset(bad, path)
    assert [p.name for p in tmp_path.iterdir()] == ["d.nc"]
    assert float(hio.load_dataset(path)["g"][0]) == 1.0


def test_atomic_output_dir_removes_its_own_stale_files(tmp_path):
    """A second write replaces the first run's files: what it no longer writes (the figure of
    an x0 not asked for again) is removed, a file the user put there is kept."""
    out = tmp_path / "out"
    with hio.atomic_output_dir(out) as tmp:
        for name in ("summary.md", "spectrum_x0-0.25.png", "spectrum_x0-0.5.png"):
            (tmp / name).write_text("run 1")
    assert (out / hio.MANIFEST).read_text().split() == [
        "spectrum_x0-0.25.png", "spectrum_x0-0.5.png", "summary.md"]
    (out / "notes.txt").write_text("mine")
    with hio.atomic_output_dir(out) as tmp:
        for name in ("summary.md", "spectrum_x0-0.25.png"):
            (tmp / name).write_text("run 2")
    assert sorted(p.name for p in out.iterdir()) == [
        hio.MANIFEST, "notes.txt", "spectrum_x0-0.25.png", "summary.md"]
    assert (out / "summary.md").read_text() == "run 2"
    # a failed write changes nothing, the manifest included
    with pytest.raises(RuntimeError):
        with hio.atomic_output_dir(out) as tmp:
            (tmp / "other.png").write_text("run 3")
            raise RuntimeError("boom")
    assert (out / hio.MANIFEST).read_text().split() == ["spectrum_x0-0.25.png", "summary.md"]
    # a manifest naming a path outside the folder is ignored (never deletes elsewhere)
    (tmp_path / "victim.txt").write_text("keep")
    (out / hio.MANIFEST).write_text("../victim.txt\nsummary.md\n")
    with hio.atomic_output_dir(out) as tmp:
        (tmp / "summary.md").write_text("run 4")
    assert (tmp_path / "victim.txt").read_text() == "keep"


def _study_like_dataset():
    """A Dataset with what a study's results hold (floats with NaN, booleans, integers, a
    non-dimension coordinate, a scalar, a dimension without coordinate, a time, string,
    number and list attributes)."""
    import xarray as xr

    rng = np.random.default_rng(3)
    psd = rng.random((2, 2, 3, 7))
    psd[0, 1, 2, 3] = np.nan
    return xr.Dataset(
        {"modal_psd": (("floor_gap", "x0", "mode", "frequency"), psd,
                       {"units": "m^2/Hz", "long_name": "modal terms"}),
         "is_maximum": (("floor_gap", "x0", "mode"), rng.random((2, 2, 3)) > 0.5),
         "count": (("mode",), np.array([1, 2, 3])),
         "harmonic_weight": (("harmonic",), rng.random(4)),
         "elapsed": ((), 1.5),
         "created": (("floor_gap",), np.array(["2026-01-01", "2026-01-02"],
                                              dtype="datetime64[ns]"))},
        coords={"floor_gap": ("floor_gap", [2e-6, 5e-6], {"units": "m"}),
                "x0": [0.5, 0.25], "mode": [1, 2, 3],
                "frequency": ("frequency", np.geomspace(1e5, 1e7, 7), {"units": "Hz"}),
                "floor_gap_over_width": ("floor_gap", [2.2, 5.5])},
        attrs={"title": "t", "case_json": '{"a": 1}', "n_modes": 3, "width_m": 9e-7,
               "task_seconds": [0.1, 0.2], "failures": "{}"})


@pytest.mark.parametrize("engine", ["h5netcdf", "netcdf4"])
def test_files_hydrofem_writes_read_back_identical_with_either_engine(tmp_path, engine):
    """A study-like Dataset written by save_dataset reads back identical with h5netcdf and
    with the netCDF-C library (netCDF4-python): users open our files with either."""
    import xarray as xr

    pytest.importorskip("netCDF4" if engine == "netcdf4" else "h5netcdf")
    ds = _study_like_dataset()
    path = hio.save_dataset(ds, tmp_path / "d.nc")
    with xr.open_dataset(path, engine=engine) as loaded:
        xr.testing.assert_identical(loaded.load(), ds)
    xr.testing.assert_identical(hio.load_dataset(path), ds)
