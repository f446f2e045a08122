"""Keywords kept for one release after their options were grouped into one object.

A public function whose options now travel as one frozen object (``execution=``,
``options=``, ``frequencies=``, ``discretisation=``) still takes the old keywords through
``**deprecated``; :func:`deprecated_keywords` checks them, warns once per call with a
:class:`DeprecationWarning` that names the new spelling, and refuses a call that gives both.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Mapping

__all__ = ["deprecated_keywords"]


def deprecated_keywords(where: str, given: Mapping, allowed: Iterable[str], new: str,
                        new_given: bool, stacklevel: int = 3) -> dict:
    """The old keywords of ``where`` in ``given``, checked and announced.

    Parameters
    ----------
    where : str
        The function, e.g. ``"solve"`` (for the messages).
    given : mapping
        The ``**deprecated`` keywords of the call.
    allowed : iterable of str
        The old keywords still accepted.
    new : str
        The new spelling, e.g. ``"execution=hydrofem.Execution(workers=..., progress=...)"``.
    new_given : bool
        Whether the call gave the new spelling too.
    stacklevel : int, optional
        As for :func:`warnings.warn`; the default 3 points at the caller of ``where``.

    Returns
    -------
    dict
        ``given`` as a dict (empty: no old keyword, no warning).

    Raises
    ------
    TypeError
        A keyword that ``where`` never took (as Python itself would).
    ValueError
        Old and new spelling in one call.
    """
    allowed = tuple(allowed)
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise TypeError(f"{where}() got an unexpected keyword argument {unknown[0]!r}")
    if not given:
        return {}
    names = ", ".join(f"{k}=" for k in given)
    if new_given:
        raise ValueError(f"{where}: give either {new} or the deprecated {names}, not both")
    warnings.warn(f"{where}({', '.join(f'{k}=...' for k in given)}) is deprecated and will be "
                  f"removed in the next release; use {new}", DeprecationWarning,
                  stacklevel=stacklevel)
    return dict(given)
