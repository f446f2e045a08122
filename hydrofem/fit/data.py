"""Reading and checking measured spectra: two-column CSV/TSV text, ``.npz`` and HDF5.

A measured spectrum is a one-sided PSD per Hz on a strictly increasing frequency axis, e.g. a
Welch estimate averaged over K segments. :func:`read_spectrum` reads one from a file;
:func:`check_spectrum` validates arrays (shape, NaNs, sign, order) and drops the DC bin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["MeasuredSpectrum", "check_spectrum", "read_spectrum"]

#: Names tried, in order, for the frequency and PSD arrays of .npz and HDF5 files.
FREQUENCY_KEYS = ("frequencies", "frequency", "f", "freq", "x")
PSD_KEYS = ("psd", "power", "pxx", "y")
#: Names tried for the number of averaged segments and the temperature (K).
AVERAGES_KEYS = ("n_averages", "averages", "n_avgs", "navg")
TEMPERATURE_KEYS = ("temperature", "temp")
TEXT_SUFFIXES = (".csv", ".tsv", ".txt", ".dat")


@dataclass(frozen=True)
class MeasuredSpectrum:
    """A measured one-sided PSD per Hz.

    Attributes
    ----------
    frequencies : ndarray
        f in Hz, strictly increasing, > 0 (the DC bin removed).
    psd : ndarray
        PSD per Hz (m^2/Hz, or detector units^2/Hz), >= 0.
    n_averages : int or None
        Number of averaged segments K if the file says so.
    temperature : float or None
        Temperature in K if the file says so.
    source : str
        Where it came from.
    dropped_dc : bool
        Whether a bin at f = 0 was removed.
    """

    frequencies: np.ndarray
    psd: np.ndarray
    n_averages: int | None = None
    temperature: float | None = None
    source: str = ""
    dropped_dc: bool = False
    metadata: dict = field(default_factory=dict, repr=False)


def check_spectrum(frequencies, psd, source: str = "spectrum") -> tuple[np.ndarray, np.ndarray,
                                                                          bool]:
    """Validate a spectrum; return (f, psd, dropped_dc) with a DC bin (f = 0) removed.

    Raises ``ValueError`` naming the problem: not 1-D or unequal lengths, fewer than 8 bins,
    NaN/inf, a frequency <= 0 other than one leading DC bin, an axis that is not strictly
    increasing, or a negative PSD.
    """
    f = np.asarray(frequencies, dtype=float)
    p = np.asarray(psd, dtype=float)
    if f.ndim != 1 or p.ndim != 1 or f.shape != p.shape:
        raise ValueError(f"{source}: frequencies and psd must be 1-D arrays of equal length, "
                         f"got shapes {f.shape} and {p.shape}")
    for name, a in (("frequencies", f), ("psd", p)):
        bad = ~np.isfinite(a)
        if bad.any():
            raise ValueError(f"{source}: {name} has {int(bad.sum())} NaN/inf value(s) "
                             f"(first at index {int(np.flatnonzero(bad)[0])})")
    dropped = False
    if f.size and f[0] == 0.0:  # the DC bin carries the mean (and drift), not the thermal PSD
        f, p, dropped = f[1:], p[1:], True
    if f.size < 8:
        raise ValueError(f"{source}: need at least 8 frequency bins, got {f.size}")
    # the order first: a descending column ends at its DC bin, which is no "f <= 0" problem
    if np.any(np.diff(f) <= 0.0):
        i = int(np.flatnonzero(np.diff(f) <= 0.0)[0])
        raise ValueError(f"{source}: frequencies must be strictly increasing; f[{i}] = "
                         f"{f[i]!r} Hz >= f[{i + 1}] = {f[i + 1]!r} Hz")
    if np.any(f <= 0.0):
        raise ValueError(f"{source}: frequencies must be > 0 Hz (besides one DC bin), got "
                         f"{f[f <= 0.0][0]!r}")
    if np.any(p < 0.0):
        raise ValueError(f"{source}: psd must be >= 0 (a power spectral density), got "
                         f"{int((p < 0).sum())} negative value(s), first {p[p < 0][0]!r}")
    return f, p, dropped


def read_spectrum(path, frequency_key: str | None = None, psd_key: str | None = None,
                  frequency_unit: float = 1.0, psd_unit: float = 1.0) -> MeasuredSpectrum:
    """Read a measured spectrum from a file.

    Parameters
    ----------
    path : str or Path
        ``.csv``/``.tsv``/``.txt``/``.dat`` (the first two numeric columns are f and PSD; header
        lines, and further columns, are ignored), ``.npz`` or ``.h5``/``.hdf5`` (arrays named
        by ``frequency_key``/``psd_key``, else the first of :data:`FREQUENCY_KEYS` and
        :data:`PSD_KEYS` present; K and T from :data:`AVERAGES_KEYS`, :data:`TEMPERATURE_KEYS`
        as arrays or attributes, or, in text files, from the 3rd and 4th columns of the first
        data row when the header names them ``temp`` and ``averages``).
    frequency_unit, psd_unit : float
        Factors to SI (e.g. ``psd_unit=1e-18`` for nm^2/Hz).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"spectrum file {str(path)!r} does not exist")
    suffix = path.suffix.lower()
    if suffix in TEXT_SUFFIXES:
        f, p, meta = _read_text(path)
    elif suffix == ".npz":
        with np.load(path, allow_pickle=False) as z:
            f, p, meta = _read_mapping({k: z[k] for k in z.files}, {}, path, frequency_key,
                                       psd_key)
    elif suffix in (".h5", ".hdf5"):
        f, p, meta = _read_hdf5(path, frequency_key, psd_key)
    else:
        raise ValueError(f"spectrum file {path.name!r}: unknown format {suffix!r}; use one of "
                         f"{', '.join(TEXT_SUFFIXES + ('.npz', '.h5', '.hdf5'))}")
    f, p, dropped = check_spectrum(np.asarray(f) * frequency_unit, np.asarray(p) * psd_unit,
                                   source=path.name)
    k = meta.pop("n_averages", None)
    t = meta.pop("temperature", None)
    return MeasuredSpectrum(f, p, None if k is None else int(k),
                            None if t is None else float(t), str(path), dropped, meta)


def _read_text(path: Path):
    lines = path.read_text(errors="replace").splitlines()
    rows, header, meta = [], None, {}
    for line in lines:
        cells = [c.strip() for c in (line.split("\t") if "\t" in line else
                                     line.split(",") if "," in line else line.split())]
        try:
            values = [float(c) if c else math.nan for c in cells]
        except ValueError:
            if not rows:
                header = [c.lower() for c in cells]
                continue
            raise ValueError(f"{path.name}: a non-numeric line after the data: {line!r}") \
                from None
        if len(values) < 2:
            raise ValueError(f"{path.name}: need two columns (frequency, PSD), got {line!r}")
        if not rows and header is not None:
            for j, name in enumerate(header[2:], start=2):
                if j < len(values) and math.isfinite(values[j]):
                    if any(key in name for key in TEMPERATURE_KEYS):
                        meta["temperature"] = values[j]
                    elif any(key in name for key in AVERAGES_KEYS):
                        meta["n_averages"] = values[j]
        rows.append(values[:2])
    if not rows:
        raise ValueError(f"{path.name}: no numeric rows")
    a = np.array(rows)
    return a[:, 0], a[:, 1], meta


def _read_mapping(arrays, attrs, path, frequency_key, psd_key):
    def pick(keys, explicit, what):
        if explicit is not None:
            if explicit not in arrays:
                raise ValueError(f"{path.name}: no array {explicit!r}; has {sorted(arrays)}")
            return arrays[explicit]
        for key in keys:
            if key in arrays:
                return arrays[key]
        raise ValueError(f"{path.name}: no {what} array (tried {', '.join(keys)}); has "
                         f"{sorted(arrays)}")

    f = np.asarray(pick(FREQUENCY_KEYS, frequency_key, "frequency"), dtype=float)
    p = np.asarray(pick(PSD_KEYS, psd_key, "PSD"), dtype=float)
    meta = {}
    for out, keys in (("n_averages", AVERAGES_KEYS), ("temperature", TEMPERATURE_KEYS)):
        for key in keys:
            source = arrays if key in arrays else attrs if key in attrs else None
            if source is not None:
                meta[out] = float(np.asarray(source[key]).ravel()[0])
                break
    return f, p, meta


def _read_hdf5(path: Path, frequency_key, psd_key):
    try:
        import h5py
    except ImportError:  # pragma: no cover - h5py is a dependency
        raise ValueError("reading HDF5 needs h5py (pip install h5py)") from None
    with h5py.File(path, "r") as h5:
        arrays = {k: h5[k][()] for k in h5 if isinstance(h5[k], h5py.Dataset)}
        attrs = dict(h5.attrs)
    return _read_mapping(arrays, attrs, path, frequency_key, psd_key)
