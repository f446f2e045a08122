"""On-disk cache of tabulated hydrodynamic functions.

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

import hashlib
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path

from ..io import canonical_json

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
