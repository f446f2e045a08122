"""The contract every hydrodynamic model answers.

A hydrodynamic model maps the frequency Reynolds number

    Re = rho_f omega b^2 / (4 mu_f)          (Sader 1998; the paper's Re_omega after eq:blade)

to the complex hydrodynamic function Gamma(Re) = Gamma' + i Gamma'' in Sader's (1998)
convention:

* time dependence e^{-i omega t};
* hydrodynamic force per unit length on the beam F = (pi/4) rho_f omega^2 b^2 Gamma W, with W the
  displacement amplitude (Sader 1998);
* Gamma' is the added-mass factor (Gamma' = 1 for potential flow round a circle of diameter b),
  Gamma'' > 0 is damping.

What a model is (:class:`HydrodynamicModel`):

``gamma(reynolds)``
    Gamma at Re > 0, a complex array of the input's shape (a scalar in gives a scalar out);
    invalid Re (not finite, <= 0) raises ``ValueError`` naming ``reynolds``.
``width``
    The width b in m that defines the model's Re (and normalises its Gamma), or ``None`` for a
    scale-free analytic model, whose Gamma(Re) holds for a section of any width (Sader's
    cylinder and blade). The spectrum code evaluates Re with the *beam's* width, so a model
    built for another width would be evaluated at the wrong Re: :func:`check_width` warns.
``reynolds_range`` (optional)
    ``(lo, hi)``, the Re where the model is valid or allowed (e.g. an interpolated table with
    its extrapolation range); a model without it accepts every Re > 0.

``axial_flow`` (optional capability, default False)
    True for a model whose ``gamma(reynolds, axial_wavenumber=kappa)`` gives the
    hydrodynamic function of a deflection W e^{ikx} varying along the beam with the
    dimensionless axial wavenumber kappa = k b (van Eysden & Sader 2007; b the width that
    defines Re). ``reynolds`` and ``axial_wavenumber`` broadcast against each other (the result
    has the broadcast shape); ``axial_wavenumber=0`` is the 2D Gamma(Re). Invalid kappa (< 0 or
    not finite) raises ``ValueError`` naming ``axial_wavenumber``. A model without the
    capability (Sader's 2D functions, the 2D FEM tables) must never be asked for kappa:
    :func:`gamma_at` raises ``ValueError`` naming ``axial_wavenumber`` instead of silently
    returning the 2D value, and Sader's models do the same when given ``axial_wavenumber``.
    Implementations: ``hydrofem.fem.FEMModel`` (2.5D FEM) and
    :class:`hydrofem.hydrodynamics.VanEysdenSader` (their table for the blade).

The spectrum and time-domain code only ever call ``model.gamma(reynolds)`` and read
``model.width``, so analytic models (Sader's cylinder and blade), FEM models and interpolated FEM
tables are interchangeable.
"""

from __future__ import annotations

import warnings
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import WidthMismatchWarning
from ..utils.validation import require_positive_array

#: Relative difference between a model's width and the beam's width above which
#: :func:`check_width` warns. Widths that went through a TOML file, a netCDF table or a
#: ``Rectangle`` round-trip agree to ~1e-16; 1e-9 only flags a real mismatch.
WIDTH_RTOL = 1e-9


@runtime_checkable
class HydrodynamicModel(Protocol):
    """A hydrodynamic model: ``gamma(reynolds)`` and the ``width`` that defines its Re.

    Attributes
    ----------
    width : float or None
        Width b in m that defines Re = rho_f omega b^2 / (4 mu_f) for this model; ``None`` for
        scale-free analytic models (valid for any width).
    reynolds_range : tuple of float, optional
        Not part of the structural check: models that have it state the (smallest, largest)
        Re they accept.

    Notes
    -----
    ``isinstance(obj, HydrodynamicModel)`` checks that ``gamma`` and ``width`` exist. The
    spectrum functions also accept an object with ``gamma`` only and treat it as scale-free
    (``width`` None), so models written before ``width`` was part of the contract keep working.
    """

    width: float | None

    def gamma(self, reynolds) -> np.ndarray | complex:  # pragma: no cover - protocol
        """Complex Gamma(Re) (Sader's convention), same shape as ``reynolds``."""
        ...


def as_reynolds(reynolds) -> tuple[np.ndarray, bool]:
    """Validate Reynolds numbers (finite, > 0); return (float array, at least 1-D; was_scalar)."""
    scalar = np.ndim(reynolds) == 0
    return require_positive_array("reynolds", reynolds), scalar


def as_axial_wavenumber(axial_wavenumber) -> np.ndarray:
    """Validate dimensionless axial wavenumbers kappa = k b (finite, >= 0); float ndarray."""
    a = np.asarray(axial_wavenumber, dtype=float)
    bad = ~np.isfinite(a) | (a < 0.0)
    if bad.any():
        raise ValueError(
            "axial_wavenumber (kappa = k b, dimensionless) must be finite and >= 0; "
            f"{int(bad.sum())} value(s) are not (first: {a[bad].flat[0]!r})")
    return a


def broadcast_axial(reynolds, axial_wavenumber):
    """Validated, broadcast (Re, kappa): (re, kappa, shape); shape () for two scalars.

    ``re`` and ``kappa`` are flat float arrays of the broadcast size.
    """
    re = np.asarray(require_positive_array("reynolds", reynolds).reshape(np.shape(reynolds)))
    kappa = as_axial_wavenumber(axial_wavenumber)
    try:
        re_b, kappa_b = np.broadcast_arrays(re, kappa)
    except ValueError:
        raise ValueError(
            f"reynolds (shape {np.shape(reynolds)}) and axial_wavenumber (shape "
            f"{np.shape(axial_wavenumber)}) do not broadcast") from None
    return re_b.ravel(), kappa_b.ravel(), re_b.shape


def supports_axial_flow(model) -> bool:
    """True if ``model`` declares the ``axial_flow`` capability (see the module docstring)."""
    return bool(getattr(model, "axial_flow", False))


def no_axial_flow(model, axial_wavenumber) -> None:
    """Raise ``ValueError`` naming ``axial_wavenumber`` unless it is None (a 2D-only model)."""
    if axial_wavenumber is not None:
        raise ValueError(
            f"axial_wavenumber: the hydrodynamic model {type(model).__name__} is 2D (no axial "
            "flow); use a model with axial_flow = True (hydrofem.fem.FEMModel, "
            "hydrofem.hydrodynamics.VanEysdenSader) for a mode-dependent Gamma(Re, kappa)")


def gamma_at(model, reynolds, axial_wavenumber=None):
    """``model.gamma(reynolds)``, or with ``axial_wavenumber`` if given (never a 2D fallback).

    Raises
    ------
    ValueError
        ``axial_wavenumber`` given for a model without the ``axial_flow`` capability.
    """
    if axial_wavenumber is None:
        return model.gamma(reynolds)
    if not supports_axial_flow(model):
        no_axial_flow(model, axial_wavenumber)
    return model.gamma(reynolds, axial_wavenumber=axial_wavenumber)


def shaped_like(values: np.ndarray, reynolds):
    """Gamma values computed on ``as_reynolds(reynolds)[0]``, in the shape of ``reynolds``.

    Parameters
    ----------
    values : ndarray of complex
        One value per element of ``reynolds``, in C order (any shape of that size).
    reynolds : float or array_like
        The Re the caller was given.

    Returns
    -------
    complex or ndarray of complex
        A numpy complex scalar for a scalar ``reynolds``, else an array of its shape.
    """
    return values[0] if np.ndim(reynolds) == 0 else values.reshape(np.shape(reynolds))


def check_width(model, width: float, *, stacklevel: int = 2) -> None:
    """Warn if ``model.width`` is set and differs from ``width`` by more than :data:`WIDTH_RTOL`.

    Parameters
    ----------
    model : HydrodynamicModel
        The model; one without a ``width`` attribute counts as scale-free (no warning).
    width : float
        The beam's width b in m, with which the caller evaluates Re.
    stacklevel : int, optional
        As for :func:`warnings.warn`, counted from the caller of this function (2: the line
        that called the caller).

    Warns
    -----
    hydrofem.errors.WidthMismatchWarning
        (A UserWarning) once per call, naming both widths.
    """
    model_width = getattr(model, "width", None)
    if model_width is None or abs(model_width - width) <= WIDTH_RTOL * abs(width):
        return
    warnings.warn(
        f"the hydrodynamic model {type(model).__name__} was built for a section of width "
        f"{model_width:.6g} m, but the beam's width is {width:.6g} m; Re = rho omega b^2/(4 mu) "
        "is evaluated with the beam's width, so Gamma belongs to another section (build the "
        "model for the beam's cross-section)", WidthMismatchWarning, stacklevel=stacklevel + 1)
