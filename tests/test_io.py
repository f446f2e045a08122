"""Tests of hydrofem.io: atomic files and directories, JSON/CSV writers, netCDF datasets."""

from __future__ import annotations

import json
import os
import stat

import numpy as np
import pytest

from hydrofem import io as hio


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

    assert hio.netcdf_engine() in ("h5netcdf", "netcdf4")
    ds = xr.Dataset({"g": (("re",), np.array([1.0, 2.0 / 3.0]))}, coords={"re": [0.1, 1.0]},
                    attrs={"title": "t"})
    path = hio.save_dataset(ds, tmp_path / "d.nc")
    assert mode(path) == 0o666 & ~0o027
    loaded = hio.load_dataset(path)
    path.unlink()  # loaded into memory, the file is closed
    xr.testing.assert_identical(loaded, ds)
    assert [p.name for p in tmp_path.iterdir()] == []


def _xarray_load(path):
    import xarray as xr

    with xr.open_dataset(path, engine=hio.netcdf_engine()) as ds:
        return ds.load()


def test_plain_files_are_read_by_h5py_as_xarray_reads_them(tmp_path):
    """A Gamma-table-like file (float variables, a non-dimension coordinate, string and number
    attributes) goes the h5py path and gives the Dataset xarray gives, attribute types too."""
    import xarray as xr

    h5py = pytest.importorskip("h5py")
    rng = np.random.default_rng(1)
    ds = xr.Dataset(
        {"gamma_real": (("gap", "re"), rng.random((2, 5)), {"long_name": "G'"}),
         "gamma_imag": (("gap", "re"), rng.random((2, 5)))},
        coords={"re": ("re", np.geomspace(1e-3, 1e2, 5), {"long_name": "Re"}),
                "gap": ("gap", [2e-6, 1e-5], {"units": "m"}),
                "gap_over_width": ("gap", [2.2, 11.1], {"units": "1"})},
        attrs={"title": "t", "metadata_json": '{"a": 1}', "width_m": 9e-7, "version": 1})
    path = hio.save_dataset(ds, tmp_path / "plain.nc")
    with h5py.File(path, "r") as fh:
        plain = hio._plain_dataset(fh, h5py)
    assert plain is not None  # the fast path was taken
    reference = _xarray_load(path)
    for loaded in (plain, hio.load_dataset(path)):
        xr.testing.assert_identical(loaded, reference)
        assert list(loaded.variables) == list(reference.variables)
        assert {k: type(v) for k, v in loaded.attrs.items()} == \
            {k: type(v) for k, v in reference.attrs.items()}
        for name in reference.variables:
            assert loaded[name].attrs == reference[name].attrs
            assert loaded[name].dtype == reference[name].dtype


@pytest.mark.parametrize("extra", ["bool", "int", "time", "scaled", "dimension-only"])
def test_files_xarray_decodes_are_left_to_xarray(tmp_path, extra):
    """Variables xarray decodes (booleans, integers, times, scale factors) or a dimension
    without a coordinate variable: not plain, read by xarray (same Dataset as before)."""
    import xarray as xr

    h5py = pytest.importorskip("h5py")
    ds = xr.Dataset({"g": (("re",), np.array([1.0, 2.0]))}, coords={"re": [0.1, 1.0]})
    if extra == "bool":
        ds["failed"] = ("re", np.array([True, False]))
    elif extra == "int":
        ds["n"] = ("re", np.array([1, 2]))
    elif extra == "time":
        ds["t"] = ("re", np.array(["2020-01-01", "2020-01-02"], dtype="datetime64[ns]"))
    elif extra == "scaled":
        ds["g"].encoding.update(scale_factor=0.5, dtype="int16", _FillValue=-1)
    else:
        ds["h"] = (("mode",), np.array([3.0, 4.0, 5.0]))
    path = hio.save_dataset(ds, tmp_path / "d.nc")
    with h5py.File(path, "r") as fh:
        plain = hio._plain_dataset(fh, h5py)
    if extra == "dimension-only":  # plain, with the dimension but no coordinate
        assert plain is not None and "mode" not in plain.coords
    else:
        assert plain is None
    xr.testing.assert_identical(hio.load_dataset(path), _xarray_load(path))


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


def _h5_structure(path):
    """Every object of an HDF5 file in order, with dtype, shape, fill value, data and
    attributes (dimension lists and references by name); not the writer's _NCProperties."""
    h5py = pytest.importorskip("h5py")
    out = []
    with h5py.File(path, "r") as fh:
        out.append(("/", sorted((k, np.asarray(v).tolist()) for k, v in fh.attrs.items()
                                if k != "_NCProperties")))
        for name, obj in fh.items():
            attrs = []
            for key, value in obj.attrs.items():
                if key == "DIMENSION_LIST":
                    value = [fh[refs[0]].name for refs in value]
                elif key == "REFERENCE_LIST":
                    value = sorted((fh[ref[0]].name, int(ref[1])) for ref in value)
                else:  # bytes: NaN fill values compare equal
                    value = (np.asarray(value).dtype.str, np.asarray(value).tobytes())
                attrs.append((key, value))
            out.append((name, obj.dtype.str, obj.shape, np.asarray(obj.fillvalue).tobytes(),
                        np.asarray(obj[()]).tobytes(), sorted(attrs, key=str)))
        assert "_NCProperties" in fh.attrs
    return out


def test_plain_datasets_are_written_in_the_layout_of_h5netcdf(tmp_path):
    """save_dataset's h5py writer: the same objects, dtypes, fill values, data, attributes
    and dimension scales as xarray's h5netcdf engine writes; read back identical."""
    import xarray as xr

    ds = _study_like_dataset()
    assert hio._plain_layout(ds) is not None  # the h5py writer is taken
    ours = hio.save_dataset(ds, tmp_path / "ours.nc")
    reference = tmp_path / "reference.nc"
    ds.to_netcdf(reference, engine="h5netcdf")
    assert _h5_structure(ours) == _h5_structure(reference)
    xr.testing.assert_identical(hio.load_dataset(ours), ds)


def test_plain_writer_files_are_read_by_netcdf_c(tmp_path):
    """The netCDF-C library (netCDF4-python) reads the h5py writer's file as the Dataset
    xarray wrote."""
    import xarray as xr

    pytest.importorskip("netCDF4")
    ds = _study_like_dataset()
    ours = hio.save_dataset(ds, tmp_path / "ours.nc")
    with xr.open_dataset(ours, engine="netcdf4") as loaded:
        xr.testing.assert_identical(loaded.load(), ds)


@pytest.mark.parametrize("extra", ["string", "complex", "bool-attribute", "from-file",
                                   "empty", "slash"])
def test_datasets_the_h5py_writer_does_not_take_go_to_xarray(tmp_path, extra):
    import xarray as xr

    ds = xr.Dataset({"g": (("re",), np.array([1.0, 2.0]))}, coords={"re": [0.1, 1.0]})
    if extra == "string":
        ds["label"] = ("re", np.array(["a", "bc"]))
    elif extra == "complex":
        ds["z"] = ("re", np.array([1 + 2j, 3j]))
    elif extra == "bool-attribute":
        ds.attrs["flag"] = True
    elif extra == "from-file":
        ds = hio.load_dataset(hio.save_dataset(ds, tmp_path / "first.nc"))
        ds["g"].encoding["zlib"] = True
    elif extra == "empty":
        ds["h"] = (("mode",), np.zeros(0))
    else:  # a name that is an HDF5 group path
        ds["a/b"] = ("re", np.zeros(2))
    assert hio._plain_layout(ds) is None
    try:  # what xarray does with it (it refuses complex numbers and booleans in attributes)
        ds.to_netcdf(tmp_path / "xarray.nc", engine=hio.netcdf_engine())
    except Exception as exc:  # noqa: BLE001 - the same error from save_dataset
        with pytest.raises(type(exc)):
            hio.save_dataset(ds, tmp_path / "d.nc")
        return
    path = hio.save_dataset(ds, tmp_path / "d.nc")
    xr.testing.assert_identical(hio.load_dataset(path), _xarray_load(tmp_path / "xarray.nc"))
