"""The report's read of a :class:`~hydrofem.Results`: peaks and time series from its Dataset.

:func:`hydrofem.report.reproduce.build_report` reads the peaks (f_p, G_W,p, Q of every mode)
and the ring-downs of each case; ``Results.fem[...]`` would also re-evaluate the case's
spectrum on its whole frequency grid (for an axial-flow case the coupled spectrum, ~0.1 s a
view), which the report's tables never read and the figures (in other processes) evaluate for
themselves. :class:`ReportView` gives the same numbers from the Dataset alone
(:func:`hydrofem.schema.peaks_of`, as ``Results`` does for its views); anything else (the
Sader-blade views with their spectra, the table, the case) is the Results' own.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from ..schema import peaks_of

__all__ = ["ReportView"]


@dataclass(frozen=True)
class _Series:
    """Peaks and time series of one FEM model at one x0 (the parts of a ModelResult the
    report reads)."""

    peaks: tuple
    ringdown: np.ndarray | None
    autocorrelation: np.ndarray | None


class _FemViews(Mapping):
    def __init__(self, results):
        self._results, self._memo = results, {}
        self._keys = list(results.fem)  # the Results' keys (floor gap, x0); nothing evaluated

    def __getitem__(self, key):
        if key not in self._keys:
            raise KeyError(key)
        if key not in self._memo:
            gap, x0 = key
            ds = self._results.dataset.sel(x0=x0, floor_gap=gap)
            series = {name: ds[name].values if name in ds else None
                      for name in ("ringdown", "autocorrelation")}
            self._memo[key] = _Series(peaks_of(self._results.dataset, x0, gap), **series)
        return self._memo[key]

    def __iter__(self) -> Iterator:
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)


class ReportView:
    """``results`` as the report reads it: ``fem[(floor gap, x0)]`` and :meth:`peak` from the
    Dataset (no spectrum evaluated); every other attribute is the Results' own."""

    def __init__(self, results):
        self._results = results
        self.fem = _FemViews(results)

    def __getattr__(self, name):
        return getattr(self._results, name)

    def peak(self, floor_gap: float | None, x0: float, mode: int):
        """Peak of ``mode`` (1-based) as ``Results.peak``; ``floor_gap=None``: the blade."""
        result = self.blade[x0] if floor_gap is None else self.fem[(floor_gap, x0)]
        return result.peaks[mode - 1]
