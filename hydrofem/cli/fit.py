"""``hydrofem fit [CASE] DATA --x0 X --averages K --free a,b,... [--range LO:HI]``.

Fit the case's multimode noise model to a measured spectrum (:func:`hydrofem.fit_spectrum`),
print the values with errors and correlations, and write fit.json, fit.nc and fit.png.
The hydrodynamic model: ``--model sader-blade`` (default, unless floor_gap is free),
``sader-cylinder``, or ``table``: the case's FEM Gamma table over its floor gaps (built or
loaded from the cache; ``--table FILE`` loads a saved one instead).
"""

from __future__ import annotations

import numpy as np

from ..fit.parameters import PARAMETERS
from ..report.plotting import plot_fit
from ..study.case import load_case
from ..utils.io import atomic_output_dir, save_dataset, write_json
from ..utils.units import to_si
from ..version import __version__
from . import CommandError, add_case_argument, add_out_argument, add_workers_argument, warn
from .spectrum import MODELS


def register(subparsers) -> None:
    """Add the ``fit`` command."""
    p = subparsers.add_parser(
        "fit", help="fit the multimode noise model to a measured spectrum",
        description="Fit the case's beam model to a measured one-sided PSD (CSV/TSV, .npz, "
                    "HDF5) by Gamma(K) maximum likelihood; print values, 1-sigma errors and "
                    "correlations; write fit.json, fit.nc and fit.png.")
    add_case_argument(p)
    p.add_argument("data", metavar="DATA", help="spectrum file (f in Hz, PSD per Hz)")
    p.add_argument("--x0", type=float, default=None, metavar="X",
                   help="measurement position in (0, 1) (default: the case's first x0)")
    p.add_argument("--averages", type=float, default=None, metavar="K",
                   help="number of averaged segments (default: from the file)")
    p.add_argument("--free", default="tension,scale,background", metavar="NAMES",
                   help=f"comma-separated free parameters from {', '.join(PARAMETERS)} "
                        "(default: tension,scale,background)")
    p.add_argument("--range", default=None, metavar="LO:HI",
                   help="frequency range: numbers in Hz or quantities (114kHz:266kHz)")
    p.add_argument("--model", default=None, choices=sorted(MODELS) + ["table"],
                   help="hydrodynamic model (default: table if floor_gap is free, "
                        "else sader-blade)")
    p.add_argument("--table", default=None, metavar="FILE", help="a saved Gamma table (.nc)")
    p.add_argument("--psd-unit", type=float, default=1.0, metavar="F",
                   help="factor from the file's PSD unit to the fitted unit (default 1)")
    p.add_argument("--method", default="mle", choices=("mle", "wls"),
                   help="Gamma(K) maximum likelihood, or weighted least squares on blocks of "
                        "bins (default: mle)")
    p.add_argument("--bootstrap", type=int, default=0, metavar="N",
                   help="parametric-bootstrap refits (default 0)")
    add_workers_argument(p)
    add_out_argument(p, "fit")
    p.set_defaults(func=fit_command)


def _range(text):
    """``LO:HI`` as two frequencies in Hz (numbers in Hz, or quantities such as ``114kHz``)."""
    if text is None:
        return None
    parts = text.split(":")
    if len(parts) != 2:
        raise CommandError(f"--range must be LO:HI (numbers in Hz or quantities such as "
                           f"114kHz:266kHz), got {text!r}")
    try:
        lo, hi = (float(to_si("--range", part, "Hz")) for part in parts)
    except ValueError as exc:
        raise CommandError(str(exc)) from None
    return lo, hi


def _model(args, case, free):
    name = args.model or ("table" if "floor_gap" in free or args.table else "sader-blade")
    if name != "table":
        return MODELS[name](), name
    from ..tables import GammaTable

    if args.table:
        return GammaTable.load(args.table), f"table {args.table}"
    if len(case.floor_gaps) < 2:
        raise CommandError("floor_gap as a free parameter needs a case with >= 2 floor gaps "
                           "(or --table FILE)")
    table = GammaTable.build(case.fem_section(), case.wall_gap, case.floor_gaps,
                             case.reynolds_grid(), workers=args.workers, **dict(case.fem))
    return table, "FEM table"


def fit_command(args) -> int:
    """Handler of ``hydrofem fit``."""
    # the fitting stack: only for this command
    from ..fit import FitOptions, fit_spectrum, read_spectrum

    case = load_case(args.case)
    free = tuple(n.strip() for n in args.free.split(",") if n.strip())
    data = read_spectrum(args.data, psd_unit=args.psd_unit)
    k = args.averages if args.averages is not None else data.n_averages
    if k is None:
        raise CommandError("--averages K is required (the file does not say how many "
                           "segments were averaged)")
    x0 = args.x0 if args.x0 is not None else case.x0[0]
    model, model_name = _model(args, case, free)
    temperature = data.temperature if data.temperature is not None else case.temperature
    options = FitOptions(free=free, frequency_range=_range(args.range), method=args.method,
                         bootstrap=args.bootstrap)
    result = fit_spectrum(data.frequencies, data.psd, case.beam, case.fluid, model, x0,
                          n_averages=k, options=options, n_modes=case.n_modes,
                          temperature=temperature)
    print(f"fit of {args.data} with case {case.name} ({model_name}, x0 = {x0:g}, "
          f"T = {temperature:g} K)")
    print(result.report())
    for a, b, rho in result.correlated_pairs():
        warn(f"{a} and {b} are correlated (rho = {rho:+.3f})")
    with atomic_output_dir(args.out) as tmp:
        summary = dict(result.as_dict(), hydrofem_version=__version__, case=case.name,
                       data=str(args.data), model=model_name, x0=x0,
                       temperature_K=temperature)
        write_json(tmp / "fit.json", summary)
        save_dataset(_dataset(result), tmp / "fit.nc")
        plot_fit(result, tmp / "fit.png",
                 title=f"{case.name}: fit of {data.source.split('/')[-1]}")
        written = sorted(p.name for p in tmp.iterdir())
    print(f"wrote {len(written)} files to {args.out}: {', '.join(written)}")
    return 0


def _dataset(result):
    import xarray as xr

    terms = result.modal_psd()
    ds = xr.Dataset(
        {"psd": ("frequency", result.psd), "model_psd": ("frequency", result.model_psd()),
         "modal_psd": (("mode", "frequency"), terms),
         "used": ("frequency", result.mask.astype(np.int8)),
         "normalised_residual": ("frequency", result.normalised_residuals())},
        coords={"frequency": result.frequencies, "mode": np.arange(1, terms.shape[0] + 1)})
    for n in result.free:
        ds.attrs[f"fit_{n}"] = float(result.values[n])
        ds.attrs[f"fit_{n}_error"] = float(result.errors[n])
    ds.attrs["log_likelihood"] = result.log_likelihood
    ds.attrs["n_averages"] = result.n_averages
    return ds
