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
* netCDF files go through xarray with one engine, :data:`NETCDF_ENGINE`.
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
    "NETCDF_ENGINE",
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
#: The one netCDF engine: netCDF4-python, the netCDF-C library's own Python interface. Its
#: netCDF-4/HDF5 files read the same with h5netcdf (tests/test_io.py), and it writes and reads a
#: study's Dataset several times faster than h5netcdf.
NETCDF_ENGINE = "netcdf4"


def save_dataset(ds, path) -> Path:
    """Write an :class:`xarray.Dataset` to a netCDF-4 file atomically.

    ``Dataset.to_netcdf`` with :data:`NETCDF_ENGINE`, through :func:`atomic_write`: a failed
    write leaves no file (and an existing ``path`` untouched).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    return atomic_write(Path(path), lambda tmp: ds.to_netcdf(tmp, engine=NETCDF_ENGINE))


def load_dataset(path):
    """Read a netCDF file into memory (an :class:`xarray.Dataset`; the file is closed)."""
    import xarray as xr

    with xr.open_dataset(path, engine=NETCDF_ENGINE) as ds:
        return ds.load()
