"""What ``hydrofem run`` does: :func:`run_case`, a thin wrapper over
:func:`hydrofem.study.pipeline.solve` for one case (all its floor gaps and positions, spectra,
peaks and time series), returned as :class:`Results`: the study Dataset (schema
:mod:`hydrofem.study.schema`) with views per model, its summaries and its files.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..hydrodynamics import SaderBlade
from ..physics.spectrum import Peak, noise_spectrum
from ..study.case import Case
from ..study.pipeline import UNBOUNDED_LABEL, ModelResult, gap_label, solve
from ..study.schema import peaks_of
from ..utils.io import atomic_output_dir, check_output_path
from ..utils.parallel import Execution, execution_from

__all__ = ["Results", "StoredSpectrum", "run_case"]


@dataclass(frozen=True)
class Results:
    """What :func:`run_case` computed for one case: the study Dataset and views of it.

    Attributes
    ----------
    case : Case
        The case.
    dataset : xarray.Dataset
        The study (schema: :mod:`hydrofem.study.pipeline`); the single source of every number here.
    """

    case: Case
    dataset: object = field(repr=False)

    def __reduce__(self):
        """Pickle the case and the Dataset only (the views are rebuilt from them)."""
        return (Results, (self.case, self.dataset))

    # ---- access ------------------------------------------------------------------------
    @property
    def floor_gaps(self) -> tuple[float, ...]:
        """The case's floor gaps in m (in the case's order)."""
        return self.case.floor_gaps

    @property
    def x0(self) -> tuple[float, ...]:
        """The case's positions."""
        return self.case.x0

    @property
    def times(self) -> np.ndarray:
        """Common time axis of all ring-downs, s."""
        return self.dataset["time"].values

    @property
    def tau1(self) -> float:
        """tau_1 = 1 / f_1 (vacuum), s."""
        return 1.0 / float(self.case.beam.natural_frequencies(1)[0])

    @property
    def timings(self) -> Mapping[str, float]:
        """Wall time in s per stage of the computation (``table``, ``spectra``, ``transforms``)."""
        return MappingProxyType(json.loads(self.dataset.attrs["timings_json"]))

    @cached_property
    def table(self):
        """The FEM :class:`~hydrofem.tables.GammaTable` over all floor gaps (from the Dataset)."""
        from ..tables import GammaTable

        ds = self.dataset
        return GammaTable(values=ds["gamma_real"].values + 1j * ds["gamma_imag"].values,
                          **self._table_parts())

    @cached_property
    def axial_table(self):
        """The :class:`~hydrofem.tables.axial.AxialGammaTable` of an axial-flow run (``None``
        for 2D), from the Dataset's ``axial_gamma_*`` variables."""
        from ..tables import AxialGammaTable

        ds = self.dataset
        if "axial_gamma_real" not in ds:
            return None
        return AxialGammaTable(
            axial_wavenumbers=ds["axial_wavenumber"].values,
            values=ds["axial_gamma_real"].values + 1j * ds["axial_gamma_imag"].values,
            **self._table_parts())

    def _table_parts(self) -> dict:
        """The table arguments besides the values, as stored in the Dataset."""
        from ..tables import SectionInfo

        ds = self.dataset
        return dict(reynolds=ds["reynolds"].values, floor_gaps=ds["floor_gap"].values,
                    wall_gap=float(ds.attrs["wall_gap_m"]),
                    section=SectionInfo.from_dict(json.loads(ds.attrs["section_json"])),
                    discretisation=json.loads(ds.attrs["discretisation_json"]),
                    model=ds.attrs["hydrodynamic_model"])

    @cached_property
    def fem(self) -> Mapping[tuple[float, float], ModelResult]:
        """FEM results per (floor gap in m, x0)."""
        return _Views([(g, x) for g in self.floor_gaps for x in self.x0],
                      lambda key: self._view(*key))

    @cached_property
    def unbounded(self) -> Mapping[float, ModelResult]:
        """Results of the unbounded reference (Sader's zero-thickness blade in unbounded
        fluid) per x0."""
        return _Views(list(self.x0), lambda x: self._view(None, x))

    @property
    def blade(self) -> Mapping[float, ModelResult]:
        """Deprecated name of :attr:`unbounded` (DeprecationWarning; removed in the next
        release)."""
        warnings.warn("Results.blade is deprecated and will be removed in the next release; "
                      "use Results.unbounded", DeprecationWarning, stacklevel=2)
        return self.unbounded

    def peak(self, floor_gap: float | None, x0: float, mode: int) -> Peak:
        """Peak of ``mode`` (1-based); ``floor_gap=None``: the unbounded reference."""
        result = self.unbounded[x0] if floor_gap is None else self.fem[(floor_gap, x0)]
        return result.peaks[mode - 1]

    def _view(self, floor_gap, x0) -> ModelResult:
        ds = self.dataset.sel(x0=x0)
        prefix = "unbounded_" if floor_gap is None else ""
        if floor_gap is not None:
            ds = ds.sel(floor_gap=floor_gap)
        label = UNBOUNDED_LABEL if floor_gap is None else gap_label(floor_gap)
        return _StoredResult(lambda: self._spectrum(floor_gap, x0), label=label, x0=x0,
                             floor_gap=floor_gap, spectrum=None,
                             peaks=peaks_of(self.dataset, x0, floor_gap), times=self.times,
                             ringdown=ds[f"{prefix}ringdown"].values,
                             autocorrelation=ds[f"{prefix}autocorrelation"].values)

    def stored_spectrum(self, floor_gap: float | None, x0: float):
        """The sampled spectrum of a view as the Dataset holds it, without evaluating anything:
        a :class:`StoredSpectrum` (``frequencies`` in Hz, ``psd`` and ``modal_psd`` in m^2/Hz;
        ``floor_gap=None``: the unbounded reference); None if the run did not keep its spectra."""
        self._check_view(floor_gap, x0)
        prefix = "unbounded_" if floor_gap is None else ""
        ds = self.dataset
        if f"{prefix}psd" not in ds:
            return None
        ds = ds.sel(x0=x0) if floor_gap is None else ds.sel(x0=x0, floor_gap=floor_gap)
        return StoredSpectrum(frequencies=ds["frequency"].values, psd=ds[f"{prefix}psd"].values,
                              modal_psd=ds[f"{prefix}modal_psd"].values, x0=float(x0))

    def psd_at(self, floor_gap: float | None, x0: float, frequencies) -> np.ndarray:
        """G_W(x0, f) in m^2/Hz of a view (``floor_gap=None``: the unbounded reference) at
        ``frequencies`` in Hz, evaluated from the case and the stored table at those
        frequencies alone (e.g. a close-up): what ``view.spectrum.evaluate(f)[0]`` gives,
        without the spectrum on the case's grid."""
        self._check_view(floor_gap, x0)
        return np.asarray(self._spectrum(floor_gap, x0, frequencies).psd)

    def _check_view(self, floor_gap, x0) -> None:
        """ValueError unless (floor_gap, x0) is a view of the run (floor_gap None: the
        unbounded reference)."""
        if floor_gap is not None and floor_gap not in self.floor_gaps:
            raise ValueError(f"floor_gap must be one of the run's floor gaps "
                             f"{list(self.floor_gaps)} m (or None for the Sader blade), got "
                             f"{floor_gap!r}")
        if x0 not in self.x0:
            raise ValueError(f"x0 must be one of the run's positions {list(self.x0)}, got {x0!r}")

    def _spectrum(self, floor_gap, x0, frequencies=None):
        """The spectrum of a view, evaluated again from the case and the stored table (on the
        case's frequencies, or on ``frequencies`` in Hz)."""
        case = self.case
        f = case.frequencies() if frequencies is None else frequencies
        if floor_gap is not None and case.axial_flow:
            return self._axial_spectrum(floor_gap, x0, f)
        model = SaderBlade() if floor_gap is None else self.table.at_floor_gap(floor_gap)
        return noise_spectrum(case.beam, case.fluid, model, x0, f, case.n_modes,
                              case.temperature)

    def _axial_spectrum(self, floor_gap, x0, frequencies):
        """The coupled spectrum of an axial-flow run at (floor gap, x0), from its table."""
        from ..physics.modal import coupled_spectrum
        from ..study.axial import AxialSpectrum

        case, table = self.case, self.axial_table
        if table is None:
            raise ValueError("this axial-flow Dataset has no axial_gamma_* variables (the "
                             "'gamma' output): the spectra cannot be re-evaluated")
        return AxialSpectrum(coupled_spectrum(
            case.beam, case.fluid, table.at_floor_gap(floor_gap), x0, frequencies,
            case.n_modes, max(case.harmonics(), case.n_modes), case.hydrodynamics,
            temperature=case.temperature))

    # ---- text ----------------------------------------------------------------------------
    def summary_table(self) -> str:
        """One-screen summary: per floor gap, x0 and mode, f_p,n, G_W,p,n and Q_n vs the
        unbounded reference."""
        from .summary import summary_text

        return summary_text(self.dataset)

    def to_markdown(self) -> str:
        """Markdown version of :meth:`summary_table`."""
        from .summary import summary_markdown

        return summary_markdown(self.dataset)

    def to_dict(self) -> dict:
        """JSON-able summary (SI units; ``null`` for infinite or undefined values)."""
        from .summary import summary_dict

        return summary_dict(self.dataset)

    def to_dataset(self):
        """The study :class:`xarray.Dataset`."""
        return self.dataset

    # ---- files ---------------------------------------------------------------------------
    def write(self, out_dir) -> list[Path]:
        """Write ``results.nc``, ``summary.json``, ``summary.md`` and the PNG figures.

        Atomic: everything goes into a temporary directory next to ``out_dir`` first and is
        moved into place only when complete (:func:`hydrofem.utils.io.atomic_output_dir`).

        Returns
        -------
        list of pathlib.Path
            The files written (final locations).
        """
        out = Path(out_dir)
        with atomic_output_dir(out) as tmp:
            names = self.write_files(tmp)
        return [out / n for n in names]

    def write_files(self, directory, prefix: str = "", gamma_figure: bool = True,
                    figures: bool = True) -> list[str]:
        """Write all output files into the existing ``directory`` (not atomic); return names.

        ``figures=False``: the data files only (:func:`hydrofem.report.write_results`)."""
        from .figures import write_results

        return write_results(self, Path(directory), prefix, gamma_figure=gamma_figure,
                             figures=figures)


@dataclass(frozen=True)
class StoredSpectrum:
    """A sampled spectrum read from a study Dataset (:meth:`Results.stored_spectrum`): what the
    figures draw of a :class:`~hydrofem.physics.spectrum.Spectrum`, without its model.

    Attributes
    ----------
    frequencies : ndarray
        f in Hz.
    psd : ndarray
        Total one-sided G_W(x0, f) in m^2/Hz.
    modal_psd : ndarray
        The modal terms in m^2/Hz, shape (N, len(f)).
    x0 : float
        The position.
    """

    frequencies: np.ndarray = field(repr=False)
    psd: np.ndarray = field(repr=False)
    modal_psd: np.ndarray = field(repr=False)
    x0: float = 0.5


class _StoredResult(ModelResult):
    """A :class:`ModelResult` read from the Dataset: the peaks and time series as stored, the
    spectrum evaluated on first access (``build()``: what reads only the peaks, e.g. the
    reproduce report's tables, never evaluates a coupled spectrum again)."""

    def __init__(self, build, **fields):
        self.__dict__["_build"] = build
        super().__init__(**fields)

    @property
    def spectrum(self):
        if self.__dict__.get("_spectrum") is None:
            self.__dict__["_spectrum"] = self.__dict__["_build"]()
        return self.__dict__["_spectrum"]

    @spectrum.setter
    def spectrum(self, value):  # the dataclass __init__ (None: not evaluated yet)
        self.__dict__["_spectrum"] = value


class _Views(Mapping):
    """A read-only mapping whose values are built on first access (views of a Dataset)."""

    def __init__(self, keys, build):
        self._keys, self._build, self._memo = list(keys), build, {}

    def __getitem__(self, key):
        if key not in self._keys:
            raise KeyError(key)
        if key not in self._memo:
            self._memo[key] = self._build(key)
        return self._memo[key]

    def __iter__(self) -> Iterator:
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)


def run_case(case=None, *, out=None, execution: Execution | None = None, model_factory=None,
             cache=True, **deprecated) -> Results:
    """Run a case: FEM Gamma table, spectra, peaks and time series per floor gap and x0.

    Parameters
    ----------
    case : Case, str or path-like, optional
        A :class:`~hydrofem.study.case.Case`, a TOML case file or a built-in case name (default:
        the built-in ``paper-air``).
    out : path-like, optional
        If given, :meth:`Results.write` the outputs there (atomically).
    execution : hydrofem.Execution, optional
        Where the table build runs (default: local processes, one per core) and whether the
        long steps show progress bars (see :func:`hydrofem.solve`).
    model_factory : callable, optional
        ``model_factory(section, box, **fem)`` -> hydrodynamic model; default
        :class:`hydrofem.fem.FEMModel`.
    cache : bool
        Use the on-disk Gamma cache (default True).
    **deprecated
        ``progress``, ``workers`` (and the other fields of ``execution``), one release longer
        as keywords (DeprecationWarning).

    Returns
    -------
    Results

    Raises
    ------
    ValueError
        Unknown case or key, missing section, floor gap <= 0, x0 outside (0, 1) (all raised
        before any work or any file is written); a failed FEM solve re-raises its error.
    """
    from ..study.case import as_case

    execution = execution_from(execution, deprecated, "run_case")
    case = as_case(case)
    check_output_path(out)
    ds = solve(case, execution=execution, cache=cache, model_factory=model_factory,
               errors="raise")
    results = Results(case=case, dataset=ds)
    if out is not None:
        results.write(out)
    return results
