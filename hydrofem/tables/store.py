"""Gamma tables on disk: the stored section description, the file formats, the per-gap cache.

:class:`SectionInfo` is the fluid-independent, JSON-able description of a cross-section that
a table stores (and that names its cache files).

File formats (:meth:`GammaTable.save <hydrofem.tables.GammaTable.save>` / ``load``): netCDF-4
(``.nc``, self-describing: variables ``gamma_real``, ``gamma_imag`` over ``(floor_gap,
reynolds)``, the metadata as attributes and as one JSON attribute) or ``.npz`` (the same arrays
and JSON metadata). All values are stored exactly (float64).

Cache
-----
The cache is a flat directory of self-describing files (netCDF by default). Each file name is
human readable *and* ends in the first 12 hex digits of a SHA-256 key, so that

* a person can see in a directory listing which geometry, Re grid and discretisation a file
  holds, e.g. ``gamma_rectangle_b900nm_h93nm_wall10um_floor2um_re1e-3-1e3x40_p3_<hash12>.nc``;
* two different inputs can never map to the same file (the key covers *everything* the
  tabulated values depend on, see :func:`cache_key`).

The directory is ``$HYDROFEM_CACHE_DIR`` if that environment variable is set, else the
platform's user cache directory (``platformdirs.user_cache_dir("hydrofem")``).

Files are written atomically (temporary file in the same directory, then :func:`os.replace`),
so a crashed or concurrent writer never leaves a half-written file under the final name.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CacheWarning
from ..utils.io import NETCDF_ENGINE, atomic_write, canonical_json, load_dataset
from ..utils.validation import require_positive

__all__ = [
    "CACHE_DIR_ENV",
    "SOLVER_VERSION",
    "SectionInfo",
    "cache_dir",
    "cache_filename",
    "cache_key",
    "discretisation_label",
    "format_length",
    "format_number",
    "gap_path",
    "gap_payload",
    "hydrofem_version",
    "load_table_parts",
    "read_cached_gap",
    "save_table",
    "write_cached_gap",
]

#: Bump whenever the tabulated values or the file layout change meaning (new FEM formulation,
#: new normalisation, new file schema): every existing cache entry then misses.
SOLVER_VERSION = 1

#: Environment variable overriding the cache directory.
CACHE_DIR_ENV = "HYDROFEM_CACHE_DIR"

_SI_PREFIXES = ((1.0, "m"), (1e-3, "mm"), (1e-6, "um"), (1e-9, "nm"), (1e-12, "pm"))
_UNSAFE = re.compile(r"[^A-Za-z0-9_.+\-]")


def cache_dir(create: bool = True) -> Path:
    """Directory of the hydrofem cache.

    Parameters
    ----------
    create : bool, optional
        Create the directory (and parents) if it does not exist (default True).

    Returns
    -------
    pathlib.Path
        ``$HYDROFEM_CACHE_DIR`` if set and non-empty, else
        ``platformdirs.user_cache_dir("hydrofem")``.
    """
    env = os.environ.get(CACHE_DIR_ENV, "")
    if env:
        path = Path(env).expanduser()
    else:
        import platformdirs

        path = Path(platformdirs.user_cache_dir("hydrofem"))
    if create:
        path.mkdir(parents=True, exist_ok=True)
    return path


def cache_key(payload: Mapping) -> str:
    """SHA-256 hex digest of :func:`canonical_json` of ``payload``."""
    return hashlib.sha256(canonical_json(payload).encode("utf-8")).hexdigest()


def format_length(value: float) -> str:
    """Short SI label of a length in m for file names, e.g. ``9.3e-08`` -> ``"93nm"``.

    The prefix is chosen so that the mantissa lies in [1, 1000) where possible; the mantissa
    is written with at most 4 significant digits (the exact value is in the hash anyway).
    """
    for factor, unit in _SI_PREFIXES:
        if abs(value) >= factor:
            return f"{value / factor:.4g}{unit}"
    return f"{value / _SI_PREFIXES[-1][0]:.4g}{_SI_PREFIXES[-1][1]}"


def format_number(value: float) -> str:
    """Compact decimal label for file names, e.g. ``0.001`` -> ``"1e-3"``, ``40.0`` -> ``"40"``."""
    if value == 0 or not math.isfinite(value):
        return f"{value:g}"
    exponent = math.floor(math.log10(abs(value)))
    if -2 <= exponent <= 2:
        return f"{value:.4g}"
    mantissa = round(value / 10.0**exponent, 3)
    if abs(mantissa) >= 10:  # rounding carried over, e.g. 9.9996e-4
        mantissa, exponent = mantissa / 10, exponent + 1
    return f"{mantissa:g}e{exponent}"


def cache_filename(readable_parts: list[str], key: str, suffix: str = ".nc") -> str:
    """File name ``<part>_<part>_..._<key[:12]><suffix>`` with unsafe characters removed.

    The readable part is truncated to 180 characters; uniqueness comes from the hash.
    """
    readable = "_".join(_UNSAFE.sub("", p) for p in readable_parts if p)
    return f"{readable[:180]}_{key[:12]}{suffix}"


def hydrofem_version() -> str:
    """Installed hydrofem version, or ``"0+unknown"`` when running from a source tree
    (``hydrofem.__version__``, read once from the package metadata at import; every
    GammaTable records it)."""
    from ..version import __version__

    return __version__


def discretisation_label(disc: Mapping) -> str:
    """E.g. ``{"order": 3, "far_h": 0.5}`` -> ``"p3_far_h0.5"`` (for file names)."""
    items = sorted(disc.items(), key=lambda kv: (kv[0] != "order", kv[0]))
    out = []
    for k, v in items:
        name = "p" if k == "order" else k
        val = format_number(float(v)) if isinstance(v, (int, float)) and not \
            isinstance(v, bool) else str(v)
        out.append(f"{name}{val}")
    return "_".join(out)


# --------------------------------------------------------------------------------------------
# the stored description of a section
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SectionInfo:
    """Fluid-independent description of a beam cross-section, as stored in a table.

    Parameters
    ----------
    kind : str
        Lower-case class name of the section (``"rectangle"``, ``"circle"``, ``"polygon"``).
    params : tuple of (name, value)
        The section's constructor arguments in m (polygon points as nested tuples).
    width : float
        Width b in m (defines Re and normalises Gamma).
    height : float
        Extent in the direction of motion (the thickness) in m.
    """

    kind: str
    params: tuple
    width: float
    height: float

    @classmethod
    def from_section(cls, section) -> SectionInfo:
        """Describe a section object (``hydrofem.fem.Rectangle``, ``Circle``, ``Polygon``, ...)."""
        if isinstance(section, SectionInfo):
            return section
        if not dataclasses.is_dataclass(section) or isinstance(section, type):
            raise ValueError(
                f"section must be a section dataclass instance such as "
                f"hydrofem.fem.Rectangle(width, thickness), got {section!r}"
            )
        params = tuple((f.name, _freeze(getattr(section, f.name)))
                       for f in dataclasses.fields(section))
        width = _section_extent(section, params, ("width", "diameter"))
        height = _section_extent(section, params, ("height", "thickness", "diameter"))
        return cls(type(section).__name__.lower(), params, width, height)

    @classmethod
    def from_dict(cls, d: Mapping) -> SectionInfo:
        """Inverse of :meth:`as_dict`."""
        params = tuple((str(k), _freeze(v)) for k, v in d["params"].items())
        return cls(str(d["kind"]), params, float(d["width"]), float(d["height"]))

    def as_dict(self) -> dict:
        """JSON-able dict (kind, params, width, height)."""
        return {"kind": self.kind, "params": dict(self.params), "width": self.width,
                "height": self.height}

    @property
    def thickness_over_width(self) -> float:
        """Aspect ratio height / width (dimensionless)."""
        return self.height / self.width

    def label(self) -> str:
        """Short readable label, e.g. ``rectangle_b900nm_h93nm`` (used in cache file names)."""
        fl = format_length
        if self.kind == "circle":
            return f"circle_d{fl(self.width)}"
        extra = ""
        points = dict(self.params).get("points")
        if isinstance(points, tuple):
            extra = f"_n{len(points)}"
        return f"{self.kind}_b{fl(self.width)}_h{fl(self.height)}{extra}"


def _freeze(value):
    """Hashable, JSON-able form of a section parameter (floats, nested tuples)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_freeze(v) for v in (value.tolist() if isinstance(value, np.ndarray)
                                          else value))
    if isinstance(value, (bool, str)) or value is None:
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    return float(value)


def _section_extent(section, params, names) -> float:
    for name in names:
        v = getattr(section, name, None)
        if v is not None and not callable(v):
            return require_positive(f"section.{name}", v, "m")
    points = dict(params).get("points")
    if points is not None:
        p = np.asarray(points, dtype=float)
        axis = 0 if names[0] == "width" else 1
        return require_positive("section extent", np.ptp(p[:, axis]), "m")
    raise ValueError(f"cannot determine {names[0]} of section {section!r}")


# --------------------------------------------------------------------------------------------
# the per-gap cache
# --------------------------------------------------------------------------------------------
def gap_payload(*, model: str, section: Mapping, wall_gap: float, floor_gap: float,
                reynolds: np.ndarray, discretisation: Mapping) -> dict:
    """Everything Gamma at one floor gap depends on (the input of :func:`cache_key`).

    Parameters
    ----------
    model : str
        Identity of the model factory (import path, see ``GammaTable.build``).
    section : mapping
        ``SectionInfo.as_dict()`` of the cross-section (lengths in m).
    wall_gap, floor_gap : float
        Gaps in m.
    reynolds : numpy.ndarray
        The sorted Re grid.
    discretisation : mapping
        The model factory's keywords.
    """
    return {
        "schema": "hydrofem.GammaTable/gap",
        "solver_version": SOLVER_VERSION,
        "hydrofem_version": hydrofem_version(),
        "model": model,
        "section": section,
        "wall_gap": wall_gap,
        "floor_gap": floor_gap,
        "reynolds": reynolds,
        "discretisation": discretisation,
    }


def gap_path(payload: Mapping, label: str) -> Path:
    """Cache file of a :func:`gap_payload`, e.g. ``gamma_<label>_wall10um_..._<hash12>.nc``.

    ``label`` is the section's ``SectionInfo.label()``. Creates the cache directory.
    """
    key = cache_key(payload)
    fn, re_grid = format_number, payload["reynolds"]
    parts = [
        "gamma",
        label,
        f"wall{format_length(payload['wall_gap'])}",
        f"floor{format_length(payload['floor_gap'])}",
        f"re{fn(re_grid[0])}-{fn(re_grid[-1])}x{re_grid.size}",
        discretisation_label(payload["discretisation"]),
    ]
    kappa = payload.get("axial_wavenumbers")  # axial tables (hydrofem.tables.axial) only
    if kappa is not None:
        parts.insert(-1, f"kappa{fn(kappa[0])}-{fn(kappa[-1])}x{len(kappa)}")
    return cache_dir() / cache_filename(parts, key, ".nc")


def read_cached_gap(payload: Mapping, label: str, load: Callable):
    """Gamma row of one gap from the cache, or None on a miss (warning if unreadable).

    Parameters
    ----------
    payload : mapping
        From :func:`gap_payload`.
    label : str
        The section's label (file name).
    load : callable
        ``load(path) -> GammaTable`` (``GammaTable.load``).

    Returns
    -------
    numpy.ndarray of complex or None
        Gamma over the Re grid (over (kappa, Re) for an axial payload, one with
        ``axial_wavenumbers``); None if there is no (usable) file. An unreadable file, or one
        whose contents do not match ``payload``, gives a warning and None (it is rebuilt).
    """
    try:
        path = gap_path(payload, label)
    except OSError as exc:
        warnings.warn(f"hydrofem cache directory unusable ({exc}); not caching", CacheWarning,
                      stacklevel=4)
        return None
    if not path.exists():
        return None
    try:
        table = load(path)
        found = {**payload, "hydrofem_version": table.hydrofem_version,
                 "model": table.model, "section": table.section.as_dict(),
                 "wall_gap": table.wall_gap, "floor_gap": float(table.floor_gaps[0]),
                 "reynolds": table.reynolds, "discretisation": table.discretisation,
                 "solver_version": table.solver_version}
        if "axial_wavenumbers" in payload:
            found["axial_wavenumbers"] = table.axial_wavenumbers
        if table.floor_gaps.size != 1 or canonical_json(found) != canonical_json(payload):
            raise ValueError("contents do not match the cache key")
        return np.array(table.values[0])
    except Exception as exc:  # noqa: BLE001 - any unreadable cache file is rebuilt
        warnings.warn(f"ignoring unreadable hydrofem cache file {path} "
                      f"({type(exc).__name__}: {exc}); rebuilding it", CacheWarning,
                      stacklevel=4)
        return None


def write_cached_gap(payload: Mapping, label: str, table) -> None:
    """Write the one-gap ``table`` (a GammaTable) as the cache file of ``payload``, atomically.

    An unwritable cache gives a warning, not an error.
    """
    try:
        atomic_write(gap_path(payload, label), table.save)
    except OSError as exc:
        warnings.warn(f"could not write the hydrofem cache ({exc}); continuing without",
                      CacheWarning, stacklevel=4)


# --------------------------------------------------------------------------------------------
# file formats
# --------------------------------------------------------------------------------------------
def format_of(path: Path) -> str:
    """``"nc"`` or ``"npz"`` from the suffix of ``path`` (ValueError otherwise)."""
    suffix = path.suffix.lower()
    if suffix == ".nc":
        return "nc"
    if suffix == ".npz":
        return "npz"
    raise ValueError(f"path must end in .nc (netCDF) or .npz, got {str(path)!r}")


_DESCRIPTION = (
    "Sader's hydrodynamic function Gamma(Re) = Gamma' + i Gamma'' (e^{-i omega t}, "
    "Re = rho omega b^2 / (4 mu), Gamma'' > 0 damping) of a beam cross-section in a "
    "rectangular box; depends only on Re and the geometry ratios, i.e. fluid-independent."
)


def _save_netcdf(table, path: Path) -> None:
    import xarray as xr

    meta = table.metadata
    attrs = {
        "title": "hydrofem Gamma table",
        "description": _DESCRIPTION,
        "metadata_json": canonical_json(meta),
        "section_type": table.section.kind,
        "section_width_m": table.section.width,
        "section_height_m": table.section.height,
        "section_params_json": canonical_json(dict(table.section.params)),
        "wall_gap_m": table.wall_gap,
        "thickness_over_width": table.thickness_over_width,
        "wall_gap_over_width": table.wall_gap_over_width,
        "discretisation_json": canonical_json(table.discretisation),
        "model": table.model,
        "hydrofem_version": table.hydrofem_version,
        "created": table.created,
        "solver_version": table.solver_version,
    }
    dims = ("floor_gap", "reynolds")
    ds = xr.Dataset(
        data_vars={
            "gamma_real": (dims, table.values.real, {"long_name": "Gamma' (added mass)"}),
            "gamma_imag": (dims, table.values.imag, {"long_name": "Gamma'' (damping)"}),
        },
        coords={
            "reynolds": ("reynolds", table.reynolds,
                         {"long_name": "frequency Reynolds number rho omega b^2 / (4 mu)"}),
            "floor_gap": ("floor_gap", table.floor_gaps, {"units": "m"}),
            "floor_gap_over_width": ("floor_gap", table.floor_gap_over_width,
                                     {"units": "1"}),
        },
        attrs=attrs,
    )
    ds.to_netcdf(path, engine=NETCDF_ENGINE)


def save_table(table, path) -> Path:
    """Write a GammaTable to ``path``: netCDF (``.nc``) or ``.npz``, by the suffix."""
    path = Path(path)
    if format_of(path) == "nc":
        _save_netcdf(table, path)
    else:
        _save_npz(table, path)
    return path


def load_table_parts(path) -> tuple[dict, dict]:
    """The arrays (``reynolds``, ``floor_gap``, ``gamma_real``, ``gamma_imag``) and the
    metadata dict of a file written by :func:`save_table`."""
    path = Path(path)
    return _load_netcdf(path) if format_of(path) == "nc" else _load_npz(path)


_ARRAYS = ("reynolds", "floor_gap", "gamma_real", "gamma_imag")


def _load_netcdf(path: Path) -> tuple[dict, dict]:
    ds = load_dataset(path)
    arrays = {name: np.array(ds[name].values, dtype=float) for name in _ARRAYS}
    return arrays, json.loads(ds.attrs["metadata_json"])


def _save_npz(table, path: Path) -> None:
    with open(path, "wb") as fh:  # a file object: np.savez must not append ".npz"
        np.savez(
            fh,
            reynolds=table.reynolds,
            floor_gap=table.floor_gaps,
            gamma_real=table.values.real,
            gamma_imag=table.values.imag,
            metadata_json=np.array(canonical_json(table.metadata)),
            description=np.array(_DESCRIPTION),
        )


def _load_npz(path: Path) -> tuple[dict, dict]:
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: np.array(data[name], dtype=float) for name in _ARRAYS}
        meta = json.loads(str(data["metadata_json"]))
    return arrays, meta
