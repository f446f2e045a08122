"""Files: atomic writes, JSON and CSV output, netCDF datasets.

Every file hydrofem writes goes through this module, so that

* a crashed or concurrent writer never leaves a half-written file under its final name:
  :func:`atomic_write` writes a temporary file in the same directory and moves it into place
  with :func:`os.replace`; :func:`atomic_output_dir` does the same for a whole directory of
  outputs;
* files end with the user's permissions (``0o666 & ~umask``, directories ``0o777 & ~umask``),
  not the private ``0o600`` / ``0o700`` of :mod:`tempfile`;
* JSON is produced by one sanitiser, :func:`to_jsonable` (numpy scalars and arrays to Python
  numbers and lists, non-finite floats to ``null`` or an error), and cache keys by one
  canonical form, :func:`canonical_json`;
* netCDF files use one engine choice, :func:`netcdf_engine`.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path

import numpy as np

__all__ = [
    "atomic_output_dir",
    "atomic_write",
    "canonical_json",
    "check_output_path",
    "load_dataset",
    "netcdf_engine",
    "save_dataset",
    "to_jsonable",
    "write_csv",
    "write_json",
]


# --------------------------------------------------------------------------------------------
# atomic files and directories
# --------------------------------------------------------------------------------------------
#: The hidden file in an output folder that lists the files its last write made (one name per
#: line): what the next write into the folder replaces or removes (:func:`atomic_output_dir`).
MANIFEST = ".hydrofem-files"


def _umask() -> int:
    """The process's current umask (read by setting and restoring it)."""
    umask = os.umask(0o022)
    os.umask(umask)
    return umask


def atomic_write(path: Path | str, writer: Callable[[Path], None]) -> Path:
    """Write a file atomically.

    Parameters
    ----------
    path : path-like
        Final file name.
    writer : callable
        ``writer(tmp_path)`` writes the complete file to ``tmp_path`` (a fresh name in the
        same directory, with the same suffix, so format inference by suffix still works).

    Returns
    -------
    pathlib.Path
        ``path``, with permissions ``0o666 & ~umask``. On any error the temporary file is
        removed and the error re-raised; an existing file at ``path`` is then left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem[:40]}.", suffix=path.suffix)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        writer(tmp_path)
        tmp_path.chmod(0o666 & ~_umask())  # mkstemp makes it 0600
        os.replace(tmp_path, path)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return path


@contextlib.contextmanager
def atomic_output_dir(out) -> Iterator[Path]:
    """Yield a fresh temporary directory next to ``out``; move its files into ``out`` on success.

    The temporary directory ``.<name>.tmp-XXXX`` is created in the parent of ``out``. If the
    ``with`` block raises, it is deleted and ``out`` is left untouched. Otherwise, if ``out``
    does not exist the directory is renamed to ``out`` (atomic); if it exists, each file is
    moved into it with :func:`os.replace` (atomic per file, overwriting files of the same name).
    Files that an earlier write into ``out`` made and this one does not (listed in the folder's
    manifest :data:`MANIFEST`, e.g. the figure of an x0 no longer asked for) are removed, so
    the folder never mixes results of two runs; other files in ``out`` are kept.

    Raises
    ------
    ValueError
        If ``out`` exists and is not a directory, or a file to write is a directory in ``out``.
    """
    out = Path(out).expanduser().absolute()
    if out.exists() and not out.is_dir():
        raise ValueError(f"output path {str(out)!r} exists and is not a directory")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        tmp.chmod(0o777 & ~_umask())  # mkdtemp makes it 0700; the result should follow the umask
        yield tmp
        names = sorted(entry.name for entry in tmp.iterdir() if entry.name != MANIFEST)
        (tmp / MANIFEST).write_text("".join(f"{name}\n" for name in names))
        if out.exists():
            for name in names:
                if (out / name).is_dir():
                    raise ValueError(f"cannot write {str(out / name)!r}: it is a directory")
            stale = set(_manifest(out)) - set(names)
            for name in names + [MANIFEST]:
                os.replace(tmp / name, out / name)
            for name in sorted(stale):  # an earlier run's file that this run did not write
                if (out / name).is_file():
                    (out / name).unlink()
            tmp.rmdir()
        else:
            os.replace(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _manifest(out: Path) -> list[str]:
    """The file names the last write into ``out`` made (its :data:`MANIFEST`; [] if none)."""
    try:
        text = (out / MANIFEST).read_text()
    except (FileNotFoundError, NotADirectoryError, UnicodeDecodeError):
        return []
    return [line for line in text.splitlines() if line and "/" not in line and line != MANIFEST]


def check_output_path(out) -> None:
    """Raise ValueError early if ``out`` exists and is not a directory (before any work)."""
    if out is not None and Path(out).expanduser().exists() and not Path(out).expanduser().is_dir():
        raise ValueError(f"output path {str(out)!r} exists and is not a directory")


# --------------------------------------------------------------------------------------------
# JSON and CSV
# --------------------------------------------------------------------------------------------
def to_jsonable(obj, *, nonfinite: str = "null"):
    """``obj`` as plain JSON-able Python data.

    Mappings become dicts with ``str`` keys, numpy arrays, tuples and lists become lists,
    numpy scalars become Python scalars (``bool`` stays ``bool``); ``None`` and strings pass.

    Parameters
    ----------
    obj : object
        The data.
    nonfinite : {"null", "raise"}, optional
        What to do with a non-finite float (nan, +-inf): ``"null"`` (default) gives ``None``,
        ``"raise"`` a ValueError.

    Returns
    -------
    object
        dict / list / str / int / float / bool / None, recursively.

    Raises
    ------
    ValueError
        A non-finite float with ``nonfinite="raise"``, or a bad ``nonfinite``.
    TypeError
        Any other type (complex numbers, arbitrary objects, ...).
    """
    if nonfinite not in ("null", "raise"):
        raise ValueError(f"nonfinite must be 'null' or 'raise', got {nonfinite!r}")
    return _jsonable(obj, nonfinite == "raise")


def _jsonable(obj, strict: bool):
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v, strict) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist(), strict)
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v, strict) for v in obj]
    if isinstance(obj, bool):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        v = float(obj)
        if math.isfinite(v):
            return v
        if strict:
            raise ValueError(f"cannot convert the non-finite number {v!r} to JSON")
        return None
    if obj is None or isinstance(obj, str):
        return obj
    raise TypeError(f"cannot convert {type(obj).__name__} value {obj!r} to JSON")


def canonical_json(obj) -> str:
    """Deterministic JSON text of ``obj`` (sorted keys, no whitespace, exact floats).

    numpy scalars and arrays are converted to Python numbers and lists, tuples to lists
    (:func:`to_jsonable`). Floats are written with :func:`repr` (shortest round-trip form), so
    two floats give the same text if and only if they are bit-identical (apart from the sign of
    zero). Non-finite floats are rejected (ValueError), since they cannot be part of a
    meaningful key.
    """
    return json.dumps(to_jsonable(obj, nonfinite="raise"), sort_keys=True,
                      separators=(",", ":"), allow_nan=False)


def write_json(path, obj) -> Path:
    """Write ``to_jsonable(obj)`` (non-finite floats as ``null``) as indented JSON text.

    Two-space indentation, keys in the given order, a trailing newline, UTF-8. Not atomic by
    itself: write into :func:`atomic_output_dir` (or use :func:`atomic_write`).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(to_jsonable(obj), fh, indent=2, allow_nan=False)
        fh.write("\n")
    return path


def write_csv(path, header: list[str], rows: Iterable) -> Path:
    """Write a CSV file: one ``header`` row, then ``rows`` (UTF-8, ``csv`` module dialect).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(rows)
    return path


# --------------------------------------------------------------------------------------------
# netCDF
# --------------------------------------------------------------------------------------------
def netcdf_engine() -> str:
    """``"h5netcdf"`` if its HDF5 backend (h5py) is importable, else ``"netcdf4"``.

    Both write netCDF-4/HDF5 files that either engine reads.

    Raises
    ------
    ImportError
        Neither is installed.
    """
    from importlib.util import find_spec

    if find_spec("h5netcdf") is not None and find_spec("h5py") is not None:
        return "h5netcdf"
    if find_spec("netCDF4") is not None:
        return "netcdf4"
    raise ImportError("writing .nc tables needs h5netcdf with h5py (or netCDF4); "
                      "install h5py, or save as .npz")


def save_dataset(ds, path) -> Path:
    """Write an :class:`xarray.Dataset` to netCDF-4 atomically.

    A plain Dataset (:func:`_plain_layout`: in memory, without encodings, every variable
    numeric or boolean after xarray's CF encoding, attributes strings and numbers) is written
    with h5py directly, in the layout netCDF-C and h5netcdf write (~25 ms instead of ~150 ms
    for a study's 31 variables, which h5netcdf spends looking up its dimensions); any other
    through ``Dataset.to_netcdf`` (engine :func:`netcdf_engine`). Either file reads back as
    the same Dataset with either engine (tests/test_io.py).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    plain = _plain_layout(ds)
    if plain is not None:
        return atomic_write(Path(path), lambda tmp: _write_plain(plain, tmp))
    engine = netcdf_engine()
    return atomic_write(Path(path), lambda tmp: ds.to_netcdf(tmp, engine=engine))


def _plain_attribute(value) -> bool:
    """A string, a number (not a bool) or a numeric 1-D list / array: what netCDF stores as is."""
    if isinstance(value, str):
        return True
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, (int, float, np.integer, np.floating)):
        return True
    if isinstance(value, (list, tuple, np.ndarray)):
        array = np.asarray(value)
        return array.ndim == 1 and array.size > 0 and array.dtype.kind in "fiu"
    return False


def _plain_layout(ds):
    """(dimensions {name: size}, encoded variables, encoded attributes) of a Dataset that
    :func:`_write_plain` writes as ``to_netcdf`` would, or None (then ``to_netcdf`` writes it).

    The variables and attributes are xarray's own CF encoding of the Dataset (booleans become
    int8 with ``dtype = "bool"``, floats get a NaN ``_FillValue``, the non-index coordinates
    are named in ``coordinates``), so only the file layout is ours."""
    try:
        import h5py  # noqa: F401
        from xarray import conventions
    except ImportError:
        return None
    if ds.encoding or any(v.encoding or not isinstance(v.data, np.ndarray)
                          for v in ds.variables.values()):
        return None  # read from a file, chunked or lazy: xarray knows what to keep
    if not all(isinstance(k, str) and _plain_attribute(v) for k, v in ds.attrs.items()):
        return None
    try:  # xarray's own encoding; what it refuses, its to_netcdf refuses with its message
        variables, attrs = conventions.cf_encoder(*conventions.encode_dataset_coordinates(ds))
    except Exception:  # noqa: BLE001 - then to_netcdf writes it, or raises its own error
        return None
    for name, var in variables.items():
        if (not isinstance(name, str) or "/" in name or var.dtype.kind not in "fiu"
                or 0 in var.shape or any("/" in dim for dim in var.dims)):
            return None  # a group path, text, complex, objects, empty: xarray's own rules
        extra = {k: v for k, v in var.attrs.items() if k != "_FillValue"}
        if not all(isinstance(k, str) and _plain_attribute(v) for k, v in extra.items()):
            return None
        fill = var.attrs.get("_FillValue")
        if fill is not None and not (var.dtype.kind == "f" and np.isnan(fill)):
            return None
    used = set(attrs).union(*(set(var.attrs) - {"_FillValue"} for var in variables.values()))
    if _NETCDF4_INTERNAL & used:  # names the layout itself writes
        return None
    sizes = {}  # the dimensions in their order of first use, as xarray numbers them
    for var in variables.values():
        sizes.update(zip(var.dims, var.shape, strict=True))
    return sizes, variables, attrs


def _h5_attribute(value):
    """An attribute as netCDF-C and h5netcdf store it: strings as they are, numbers as
    1-element arrays."""
    if isinstance(value, str):
        return value
    return np.atleast_1d(np.asarray(value))


def _write_plain(layout, path) -> None:
    """Write :func:`_plain_layout` as a netCDF-4 file with h5py.

    The netCDF-4 layout on HDF5 (as h5netcdf writes it): links and attributes in creation
    order; a dimension is a dimension scale, its coordinate variable if there is one, else a
    float dataset named NAME = "This is a netCDF dimension but not a netCDF variable. <size>";
    its id (in the Dataset's order of dimensions) in ``_Netcdf4Dimid``; every variable's
    dimensions attached as scales and their ids in ``_Netcdf4Coordinates``, with the first's
    ``_Netcdf4Dimid``; the fill value as HDF5 fill value and ``_FillValue``; ``_NCProperties``.
    """
    import h5py

    from . import __version__

    sizes, variables, attrs = layout
    dim_ids = {name: np.int32(i) for i, name in enumerate(sizes)}
    with h5py.File(path, "w", track_order=True) as fh:
        scales = {}
        for name, size in sizes.items():
            var = variables.get(name)
            if var is not None and var.dims == (name,):
                continue  # the coordinate variable is the scale (below)
            scale = fh.create_dataset(name, shape=(size,), dtype=">f4", track_order=True)
            scale.attrs["_Netcdf4Dimid"] = dim_ids[name]
            scale.make_scale(_PHONY_DIMENSION + b"." + f"{size:10}".encode("ascii"))
            scales[name] = scale
        for name, var in variables.items():
            dset = fh.create_dataset(name, data=np.asarray(var.data), track_order=True,
                                     fillvalue=var.attrs.get("_FillValue"))
            if var.dims == (name,):
                dset.attrs["_Netcdf4Dimid"] = dim_ids[name]
                dset.make_scale(name)
                scales[name] = dset
        for name, var in variables.items():
            dset = fh[name]
            if var.dims and var.dims != (name,):
                for axis, dim in enumerate(var.dims):
                    dset.dims[axis].attach_scale(scales[dim])
            if var.dims:
                dset.attrs["_Netcdf4Coordinates"] = np.array([dim_ids[d] for d in var.dims],
                                                             dtype=np.int32)
                if var.dims != (name,):
                    dset.attrs["_Netcdf4Dimid"] = dim_ids[var.dims[0]]
            for key, value in sorted(var.attrs.items(), key=lambda item: item[0] != "_FillValue"):
                dset.attrs[key] = _h5_attribute(value)
        for key, value in attrs.items():
            fh.attrs[key] = _h5_attribute(value)
        properties = (f"version=2,hydrofem={__version__},hdf5={h5py.version.hdf5_version},"
                      f"h5py={h5py.__version__}")
        fh.attrs["_NCProperties"] = np.array(properties, dtype=h5py.string_dtype(
            encoding="ascii", length=len(properties)))


def load_dataset(path):
    """Read a netCDF file into memory (an :class:`xarray.Dataset`; the file is closed).

    A plain file (every variable floating point with at most a NaN fill value, no groups, no
    attribute that xarray's CF decoding acts on: the Gamma tables of the cache) is read with
    h5py directly (:func:`_load_plain`; ~1 ms instead of ~20 ms, and no backend start-up);
    any other file through ``xarray.open_dataset``. Both give the same Dataset.
    """
    plain = _load_plain(path)
    if plain is not None:
        return plain
    import xarray as xr

    with xr.open_dataset(path, engine=netcdf_engine()) as ds:
        return ds.load()


#: HDF5 attributes of the netCDF-4 layout (dimension scales, ids), not netCDF attributes.
_NETCDF4_INTERNAL = frozenset({"CLASS", "NAME", "REFERENCE_LIST", "DIMENSION_LIST",
                               "_Netcdf4Dimid", "_Netcdf4Coordinates", "_NCProperties",
                               "_nc3_strict", "_FillValue"})
#: Variable attributes that make xarray decode the values (scaling, masking, times, types).
_CF_DECODED = frozenset({"scale_factor", "add_offset", "missing_value", "_Unsigned", "dtype",
                         "calendar", "_Encoding", "flag_values", "flag_meanings", "bounds"})
#: The marker netCDF-4 puts in the NAME of a dimension without a coordinate variable.
_PHONY_DIMENSION = b"This is a netCDF dimension but not a netCDF variable"


def _load_plain(path):
    """The Dataset of a plain netCDF-4 file (see :func:`load_dataset`) read with h5py, or None
    if the file is not plain or h5py is missing (the caller then uses xarray)."""
    try:
        import h5py
    except ImportError:
        return None
    try:
        with h5py.File(path, "r") as fh:
            return _plain_dataset(fh, h5py)
    except OSError:
        return None  # not HDF5 (e.g. netCDF-3): xarray reads it or says why not


def _attr_value(value):
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.shape == (1,) and value.dtype.kind != "O":
        return value[0]
    return value


def _plain_dataset(fh, h5py):
    """Body of :func:`_load_plain` for an open h5py File (None: not plain)."""
    import xarray as xr

    variables, coord_names = {}, set()
    for name, obj in fh.items():
        if not isinstance(obj, h5py.Dataset) or obj.dtype.kind != "f":
            return None
        attrs = dict(obj.attrs)
        fill = attrs.get("_FillValue")
        if fill is not None and not np.all(np.isnan(np.asarray(fill, dtype=float))):
            return None
        if _CF_DECODED & set(attrs) or " since " in str(attrs.get("units", "")):
            return None
        if bytes(np.asarray(attrs.get("NAME", b""))).startswith(_PHONY_DIMENSION):
            continue  # a dimension only
        if attrs.get("CLASS") is not None and bytes(np.asarray(attrs["CLASS"])) == \
                b"DIMENSION_SCALE":
            dims = (name,)
        elif obj.ndim == 0:
            dims = ()
        elif "DIMENSION_LIST" in attrs:
            dims = tuple(fh[refs[0]].name.lstrip("/") for refs in attrs["DIMENSION_LIST"])
        else:
            return None
        coord_names.update(str(_attr_value(attrs.get("coordinates", ""))).split())
        user = {k: _attr_value(v) for k, v in attrs.items()
                if k not in _NETCDF4_INTERNAL and k != "coordinates"}
        variables[name] = xr.Variable(dims, obj[()], user)
    globals_ = {k: _attr_value(v) for k, v in fh.attrs.items() if k not in _NETCDF4_INTERNAL}
    coord_names.update(str(globals_.pop("coordinates", "")).split())
    coord_names |= {n for n, v in variables.items() if v.dims == (n,)}
    if not coord_names <= set(variables):
        return None
    return xr.Dataset({n: v for n, v in variables.items() if n not in coord_names},
                      coords={n: variables[n] for n in variables if n in coord_names},
                      attrs=globals_)
