"""Case files: a beam, a fluid, a box and what to compute, in one TOML file.

A case is read with :func:`load_case` into a frozen, validated :class:`Case`. ``load_case(None)``
returns the built-in default case :data:`DEFAULT_CASE` (``"paper-air"``), and the names of the
built-in cases (:data:`BUILTIN_CASES`: ``"paper-air"``, ``"paper-water"``) resolve without any
file, so they work after a plain (non-editable) ``pip install``. The repository's
``geometries/paper-air.toml`` and ``geometries/paper-water.toml`` are copies of the built-in
texts (``tests/test_case.py`` checks that they do not drift).

Schema
------
SI units throughout. Any key not listed is an error (``unknown key 'flor_gap' in [box];
allowed: floor_gap, wall_gap``), except inside ``[fem]``, which is passed through verbatim.

Top level
    ``name`` (string, optional; default: the file name without ``.toml``),
    ``description`` (string, optional).
``[beam]`` (required)
    ``length``, ``width``, ``thickness`` (m), ``density`` (kg/m^3), ``youngs_modulus`` (Pa),
    all > 0; ``tension`` (N, >= 0, optional, default 0). See :class:`hydrofem.beam.Beam`.
``[fluid]`` (required)
    Either ``preset = "air"`` or ``"water"`` (:data:`hydrofem.fluid.AIR`, ``WATER``) and no other
    key, or ``density`` (kg/m^3) and ``viscosity`` (Pa s) with optional ``name``,
    ``mean_free_path`` (m) and ``relaxation_time`` (s) (the last two feed the continuum
    diagnostics of :mod:`hydrofem.diagnostics`).
``[box]`` (required)
    ``wall_gap`` (m, > 0): side and top walls from the beam; ``floor_gap`` (m): a list of
    distinct floor gaps > 0 (one number is accepted as a one-element list).
``[section]`` (optional)
    ``shape = "rectangle"`` (default; the beam's width x thickness) or ``"circle"`` (diameter
    = the beam's width).
``[spectrum]`` (required)
    ``x0``: list of distinct normalised positions in (0, 1) (or one number); ``n_modes``
    (integer >= 1, default 11); ``temperature`` (K, > 0, default 298); ``f_min``, ``f_max``
    (Hz, 0 < f_min < f_max, required) and ``n_frequencies`` (integer >= 2, default 3000) of a
    log-spaced frequency grid (:meth:`Case.frequencies`).
``[fem]`` (optional)
    A table passed verbatim to ``hydrofem.fem.FEMModel(section, box, **fem)`` (``order``,
    ``section_h``, ``corner_h``, ``far_h``, ``max_reynolds``, ...); validated there.
``[table]`` (optional)
    Reynolds grid of a ``GammaTable``: ``re_min``, ``re_max`` (0 < re_min < re_max), ``n``
    (integer >= 4), ``kind`` (``"log"``, default, or ``"chebyshev"``; see
    :func:`hydrofem.tables.reynolds_grid`).

Errors are :class:`CaseError` (a ``ValueError``) naming the file, the section and the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ._validation import require_count, require_position, require_positive
from .beam import Beam
from .fluid import AIR, WATER, Fluid

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = [
    "BUILTIN_CASES",
    "Case",
    "CaseError",
    "DEFAULT_CASE",
    "FLUID_PRESETS",
    "SECTION_SHAPES",
    "load_case",
    "parse_case",
]

#: Fluids selectable with ``[fluid] preset = "..."``.
FLUID_PRESETS: Mapping[str, Fluid] = MappingProxyType({"air": AIR, "water": WATER})
#: Allowed ``[section] shape`` values.
SECTION_SHAPES = ("rectangle", "circle")
#: Allowed ``[table] kind`` values.
TABLE_KINDS = ("chebyshev", "log")

DEFAULT_N_MODES = 11
DEFAULT_TEMPERATURE = 298.0
DEFAULT_N_FREQUENCIES = 3000
_MIN_TABLE_POINTS = 4


class CaseError(ValueError):
    """A case file (or case name) that cannot be used; the message says where and why."""


# --------------------------------------------------------------------------------------------
# built-in cases (identical to geometries/*.toml; tests/test_case.py checks it)
# --------------------------------------------------------------------------------------------
_SCHEMA_COMMENT = """\
#
# Schema (SI units throughout; every key not listed here is an error):
#   name         string, optional        case name (default: the file name without .toml)
#   description  string, optional        free text
#   [beam]       required                doubly-clamped beam
#     length, width, thickness  m        (> 0)
#     density                   kg/m^3   (> 0)
#     youngs_modulus            Pa       (> 0)
#     tension                   N        (>= 0, optional, default 0)
#   [fluid]      required                EITHER  preset = "air" | "water"  (nothing else)
#                                        OR      density (kg/m^3), viscosity (Pa s), and optional
#                                                name, mean_free_path (m), relaxation_time (s)
#   [box]        required                fluid container of the FEM cross-section model
#     wall_gap                  m        side and top walls from the beam (> 0)
#     floor_gap                 m        list of floor gaps (> 0, distinct), or one number
#   [section]    optional
#     shape                     "rectangle" (default: width x thickness) | "circle" (diameter
#                                        = width)
#   [spectrum]   required
#     x0                        list of normalised positions in (0, 1), or one number
#     n_modes                   integer >= 1, optional, default 11
#     temperature               K (> 0), optional, default 298
#     f_min, f_max              Hz, 0 < f_min < f_max: log-spaced frequency grid ...
#     n_frequencies             ... of this many points (integer >= 2, optional, default 3000)
#   [fem]        optional                passed verbatim to hydrofem.fem.FEMModel (order,
#                                        section_h, corner_h, far_h, max_reynolds, ...)
#   [table]      optional                Reynolds grid of a GammaTable:
#     re_min, re_max                     0 < re_min < re_max
#     n                                  integer >= 4
#     kind                               "log" (default) | "chebyshev"
"""

_PAPER_BEAM_TOML = """\
[beam]
length = 40e-6
width = 0.9e-6
thickness = 93e-9
density = 2960.0
youngs_modulus = 300e9
tension = 8.5e-6
"""

_PAPER_SPECTRUM_TOML = """\
[section]
shape = "rectangle"

[spectrum]
x0 = [0.5, 0.25]
n_modes = 11
temperature = 298.0
f_min = 1e5
f_max = 6e7
n_frequencies = 3000

[fem]
order = 4
"""

PAPER_AIR_TOML = (
    "# hydrofem case file: Barbish & Paul, the nanobeam of Table I in atmospheric air "
    "(Table II).\n" + _SCHEMA_COMMENT + """
name = "paper-air"
description = "Barbish & Paul nanobeam in air: wall gap 10 um, floor gaps 10 um and 2 um"

""" + _PAPER_BEAM_TOML + """
[fluid]
preset = "air"

[box]
wall_gap = 10e-6
floor_gap = [10e-6, 2e-6]

""" + _PAPER_SPECTRUM_TOML + """
[table]
re_min = 1e-3
re_max = 1e2
n = 41
kind = "log"
""")

PAPER_WATER_TOML = (
    "# hydrofem case file: Barbish & Paul, the nanobeam of Table I in water (Table II).\n"
    + _SCHEMA_COMMENT + """
name = "paper-water"
description = "Barbish & Paul nanobeam in water: wall gap 5 um, floor gaps 5 um and 2 um"

""" + _PAPER_BEAM_TOML + """
[fluid]
preset = "water"

[box]
wall_gap = 5e-6
floor_gap = [5e-6, 2e-6]

""" + _PAPER_SPECTRUM_TOML + """
[table]
re_min = 1e-2
re_max = 1e3
n = 41
kind = "log"
""")

#: TOML text of every built-in case, by name (what ``load_case(name)`` resolves to).
BUILTIN_CASES: Mapping[str, str] = MappingProxyType({
    "paper-air": PAPER_AIR_TOML,
    "paper-water": PAPER_WATER_TOML,
})
#: Name of the case used when none is given (``load_case(None)``, ``hydrofem spectrum``).
DEFAULT_CASE = "paper-air"


# --------------------------------------------------------------------------------------------
# the Case
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """A validated case: the beam, the fluid, the box and the spectrum to compute.

    Attributes
    ----------
    name : str
        Case name.
    beam : Beam
        The beam.
    fluid : Fluid
        The fluid.
    wall_gap : float
        Distance from the beam to the side and top walls, m.
    floor_gaps : tuple of float
        Floor gaps l_f to study, m (distinct).
    x0 : tuple of float
        Normalised measurement positions in (0, 1) (distinct).
    n_modes : int
        Number of modes in the spectrum sums.
    temperature : float
        T in K.
    f_min, f_max : float
        Frequency range of the spectrum, Hz.
    n_frequencies : int
        Number of log-spaced frequencies.
    section : str
        Cross-section shape for FEM, ``"rectangle"`` or ``"circle"``.
    fem : Mapping
        Discretisation options for ``hydrofem.fem.FEMModel`` (read-only, verbatim).
    table : Mapping
        ``GammaTable`` Reynolds grid (``re_min``, ``re_max``, ``n``, ``kind``), or empty.
    description : str
        Free text.
    source : str
        Where the case came from (a path or ``"built-in:<name>"``); not compared.
    """

    name: str
    beam: Beam
    fluid: Fluid
    wall_gap: float
    floor_gaps: tuple[float, ...]
    x0: tuple[float, ...]
    f_min: float
    f_max: float
    n_frequencies: int = DEFAULT_N_FREQUENCIES
    n_modes: int = DEFAULT_N_MODES
    temperature: float = DEFAULT_TEMPERATURE
    section: str = "rectangle"
    fem: Mapping = field(default_factory=dict, hash=False)
    table: Mapping = field(default_factory=dict, hash=False)
    description: str = ""
    source: str = field(default="", compare=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.beam, Beam):
            raise ValueError(f"beam must be a hydrofem.Beam, got {type(self.beam).__name__}")
        if not isinstance(self.fluid, Fluid):
            raise ValueError(f"fluid must be a hydrofem.Fluid, got {type(self.fluid).__name__}")
        object.__setattr__(self, "wall_gap", require_positive("wall_gap", self.wall_gap, "m"))
        gaps = tuple(require_positive("floor_gap", g, "m") for g in _as_tuple(self.floor_gaps))
        if not gaps:
            raise ValueError("floor_gap must list at least one floor gap (in m)")
        _require_distinct("floor_gap", gaps)
        object.__setattr__(self, "floor_gaps", gaps)
        x0 = tuple(require_position("x0", x) for x in _as_tuple(self.x0))
        if not x0:
            raise ValueError("x0 must list at least one position in (0, 1)")
        _require_distinct("x0", x0)
        object.__setattr__(self, "x0", x0)
        object.__setattr__(self, "f_min", require_positive("f_min", self.f_min, "Hz"))
        object.__setattr__(self, "f_max", require_positive("f_max", self.f_max, "Hz"))
        if not self.f_min < self.f_max:
            raise ValueError(f"f_min must be < f_max, got f_min={self.f_min!r} Hz, "
                             f"f_max={self.f_max!r} Hz")
        object.__setattr__(self, "n_frequencies",
                           require_count("n_frequencies", self.n_frequencies, minimum=2))
        object.__setattr__(self, "n_modes", require_count("n_modes", self.n_modes))
        object.__setattr__(self, "temperature",
                           require_positive("temperature", self.temperature, "K"))
        if self.section not in SECTION_SHAPES:
            raise ValueError(f"section shape must be one of {', '.join(SECTION_SHAPES)}, "
                             f"got {self.section!r}")
        if not isinstance(self.fem, Mapping):
            raise ValueError(f"fem must be a mapping, got {type(self.fem).__name__}")
        object.__setattr__(self, "fem", MappingProxyType(dict(self.fem)))
        object.__setattr__(self, "table", MappingProxyType(_validated_table(self.table)))

    # ------------------------------------------------------------------ derived
    @property
    def frequency_range(self) -> tuple[float, float, int]:
        """(f_min in Hz, f_max in Hz, n_frequencies)."""
        return self.f_min, self.f_max, self.n_frequencies

    def frequencies(self) -> np.ndarray:
        """The log-spaced frequency grid f in Hz (``n_frequencies`` points, f_min ... f_max)."""
        return np.geomspace(self.f_min, self.f_max, self.n_frequencies)

    def reynolds_grid(self) -> np.ndarray:
        """Re grid of the case's Gamma table: its ``[table]``, else one covering the spectrum
        (:func:`hydrofem.tables.reynolds_grid_for`)."""
        from .tables import reynolds_grid, reynolds_grid_for

        t = self.table
        if t:
            return reynolds_grid(t["re_min"], t["re_max"], t["n"], t["kind"])
        return reynolds_grid_for(self.beam, self.fluid, self.n_modes)

    def fem_section(self):
        """FEM cross-section: ``hydrofem.fem.Rectangle(width, thickness)`` or ``Circle(width)``."""
        from .fem.geometry import Circle, Rectangle

        if self.section == "circle":
            return Circle(self.beam.width)
        return Rectangle(self.beam.width, self.beam.thickness)

    def boxes(self) -> tuple:
        """One ``hydrofem.fem.Box(wall_gap, floor_gap)`` per floor gap."""
        from .fem.geometry import Box

        return tuple(Box(self.wall_gap, g) for g in self.floor_gaps)


def _as_tuple(values) -> tuple:
    if isinstance(values, (str, bytes)):
        raise ValueError(f"expected a number or a list of numbers, got {values!r}")
    if np.ndim(values) == 0:
        return (values,)
    return tuple(values)


def _require_distinct(name: str, values: tuple[float, ...]) -> None:
    if len(set(values)) != len(values):
        raise ValueError(f"{name} values must be distinct, got {list(values)!r}")


def _validated_table(table: Mapping) -> dict:
    if not isinstance(table, Mapping):
        raise ValueError(f"table must be a mapping, got {type(table).__name__}")
    table = dict(table)
    if not table:
        return table
    _check_keys("table", table, {"re_min", "re_max", "n", "kind"}, required=("re_min", "re_max",
                                                                                "n"))
    lo = require_positive("re_min", table["re_min"])
    hi = require_positive("re_max", table["re_max"])
    if not lo < hi:
        raise ValueError(f"re_min must be < re_max, got re_min={lo!r}, re_max={hi!r}")
    out = {"re_min": lo, "re_max": hi,
           "n": require_count("n", table["n"], minimum=_MIN_TABLE_POINTS),
           "kind": table.get("kind", "log")}
    if out["kind"] not in TABLE_KINDS:
        raise ValueError(f"kind must be one of {', '.join(TABLE_KINDS)}, got {out['kind']!r}")
    return out


# --------------------------------------------------------------------------------------------
# parsing
# --------------------------------------------------------------------------------------------
_TOP_KEYS = {"name", "description", "beam", "fluid", "box", "section", "spectrum", "fem",
             "table"}
_REQUIRED_SECTIONS = ("beam", "fluid", "box", "spectrum")
_BEAM_KEYS = {"length", "width", "thickness", "density", "youngs_modulus", "tension"}
_FLUID_KEYS = {"preset", "density", "viscosity", "name", "mean_free_path", "relaxation_time"}
_BOX_KEYS = {"wall_gap", "floor_gap"}
_SECTION_KEYS = {"shape"}
_SPECTRUM_KEYS = {"x0", "n_modes", "temperature", "f_min", "f_max", "n_frequencies"}
#: Section of each Case field, to locate an error message that starts with the field's name.
_FIELD_SECTION = {
    **{k: "box" for k in _BOX_KEYS},
    **{k: "spectrum" for k in _SPECTRUM_KEYS},
    **{k: "table" for k in ("re_min", "re_max", "n", "kind")},
}


def _where(section: str | None) -> str:
    return "at the top level" if section is None else f"in [{section}]"


def _check_keys(section: str | None, data: Mapping, allowed: set[str],
                required: tuple[str, ...] = ()) -> None:
    """Raise for the first unknown key (listing the allowed ones) or missing required key."""
    for key in data:
        if key not in allowed:
            raise ValueError(f"unknown key {key!r} {_where(section)}; "
                             f"allowed: {', '.join(sorted(allowed))}")
    for key in required:
        if key not in data:
            raise ValueError(f"missing required key {key!r} {_where(section)}")


def _table(data: Mapping, section: str) -> Mapping:
    value = data[section]
    if not isinstance(value, Mapping):
        raise ValueError(f"[{section}] must be a table (a [{section}] section), got "
                         f"{type(value).__name__} {value!r}")
    return value


def _number(section: str, key: str, value) -> float:
    """A TOML number (int or float, not bool) as float; strings are rejected with a hint."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = " (remove the quotes)" if isinstance(value, str) else ""
        raise ValueError(f"[{section}] {key} must be a number, got {value!r}{hint}")
    return float(value)


def _integer(section: str, key: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"[{section}] {key} must be an integer, got {value!r}")
    return value


def _string(section: str | None, key: str, value) -> str:
    if not isinstance(value, str):
        where = "" if section is None else f"[{section}] "
        raise ValueError(f"{where}{key} must be a string, got {value!r}")
    return value


def _numbers(section: str, key: str, value) -> tuple[float, ...]:
    """A number or a list of numbers as a tuple of floats."""
    values = value if isinstance(value, list) else [value]
    return tuple(_number(section, key, v) for v in values)


def _prefixed(section: str, build):
    """Run ``build()``; prefix a ValueError from a constructor with the section name."""
    try:
        return build()
    except CaseError:
        raise
    except ValueError as exc:
        message = str(exc)
        raise ValueError(message if message.startswith("[") else f"[{section}] {message}") from None


def _parse_beam(data: Mapping) -> Beam:
    _check_keys("beam", data, _BEAM_KEYS,
                required=("length", "width", "thickness", "density", "youngs_modulus"))
    values = {k: _number("beam", k, v) for k, v in data.items()}
    return _prefixed("beam", lambda: Beam(**values))


def _parse_fluid(data: Mapping) -> Fluid:
    _check_keys("fluid", data, _FLUID_KEYS)
    if "preset" in data:
        preset = _string("fluid", "preset", data["preset"])
        others = sorted(k for k in data if k != "preset")
        if others:
            raise ValueError(f"[fluid] preset cannot be combined with other keys "
                             f"(got {', '.join(others)}); give either preset or density and "
                             f"viscosity")
        if preset not in FLUID_PRESETS:
            raise ValueError(f"[fluid] unknown preset {preset!r}; allowed: "
                             f"{', '.join(FLUID_PRESETS)}")
        return FLUID_PRESETS[preset]
    _check_keys("fluid", data, _FLUID_KEYS, required=("density", "viscosity"))
    values = {k: _number("fluid", k, v) for k, v in data.items() if k != "name"}
    if "name" in data:
        values["name"] = _string("fluid", "name", data["name"])
    return _prefixed("fluid", lambda: Fluid(**values))


def parse_case(data: Mapping, name: str | None = None, source: str = "") -> Case:
    """Build a :class:`Case` from the parsed TOML ``data`` (a nested dict).

    Parameters
    ----------
    data : Mapping
        The TOML document as returned by ``tomllib.loads``.
    name : str, optional
        Name to use when ``data`` has no ``name`` key (e.g. the file stem).
    source : str, optional
        Description of the origin, used in error messages and stored in ``Case.source``.

    Raises
    ------
    CaseError
        With the source, section and key in the message.
    """
    try:
        return _parse_case(data, name, source)
    except CaseError:
        raise
    except ValueError as exc:
        prefix = f"{source}: " if source else ""
        raise CaseError(f"{prefix}{exc}") from None


def _parse_case(data: Mapping, name: str | None, source: str) -> Case:
    _check_keys(None, data, _TOP_KEYS)
    for section in _REQUIRED_SECTIONS:
        if section not in data:
            raise ValueError(f"missing required section [{section}]")
    case_name = _string(None, "name", data.get("name", name or ""))
    if not case_name:
        raise ValueError("missing 'name' (no file name to take it from)")
    description = _string(None, "description", data.get("description", ""))

    beam = _parse_beam(_table(data, "beam"))
    fluid = _parse_fluid(_table(data, "fluid"))

    box = _table(data, "box")
    _check_keys("box", box, _BOX_KEYS, required=("wall_gap", "floor_gap"))
    wall_gap = _number("box", "wall_gap", box["wall_gap"])
    floor_gaps = _numbers("box", "floor_gap", box["floor_gap"])

    shape = "rectangle"
    if "section" in data:
        section = _table(data, "section")
        _check_keys("section", section, _SECTION_KEYS)
        shape = _string("section", "shape", section.get("shape", "rectangle"))
        if shape not in SECTION_SHAPES:
            raise ValueError(f"[section] shape must be one of {', '.join(SECTION_SHAPES)}, "
                             f"got {shape!r}")

    spec = _table(data, "spectrum")
    _check_keys("spectrum", spec, _SPECTRUM_KEYS, required=("x0", "f_min", "f_max"))
    x0 = _numbers("spectrum", "x0", spec["x0"])
    options = {
        "f_min": _number("spectrum", "f_min", spec["f_min"]),
        "f_max": _number("spectrum", "f_max", spec["f_max"]),
        "n_frequencies": _integer("spectrum", "n_frequencies",
                                  spec.get("n_frequencies", DEFAULT_N_FREQUENCIES)),
        "n_modes": _integer("spectrum", "n_modes", spec.get("n_modes", DEFAULT_N_MODES)),
        "temperature": _number("spectrum", "temperature",
                               spec.get("temperature", DEFAULT_TEMPERATURE)),
    }

    fem = _table(data, "fem") if "fem" in data else {}
    table = _table(data, "table") if "table" in data else {}
    if table:
        _check_keys("table", table, {"re_min", "re_max", "n", "kind"},
                    required=("re_min", "re_max", "n"))
        table = {k: (_string("table", k, v) if k == "kind" else
                     _integer("table", k, v) if k == "n" else _number("table", k, v))
                 for k, v in table.items()}

    # Ranges, distinctness etc. are checked by Case.__post_init__; name the section in errors.
    try:
        return Case(name=case_name, beam=beam, fluid=fluid, wall_gap=wall_gap,
                    floor_gaps=floor_gaps, x0=x0, section=shape, fem=fem, table=table,
                    description=description, source=source, **options)
    except ValueError as exc:
        message = str(exc)
        section = _FIELD_SECTION.get(message.split(" ", 1)[0])
        if section is None or message.startswith("["):
            raise
        raise ValueError(f"[{section}] {message}") from None


def _load_text(text: str, name: str | None, source: str) -> Case:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: invalid TOML: {exc}") from None
    return parse_case(data, name=name, source=source)


def load_case(path_or_name=None) -> Case:
    """Load a case from a TOML file or by the name of a built-in case.

    Parameters
    ----------
    path_or_name : str, os.PathLike or None
        ``None``: the built-in :data:`DEFAULT_CASE`. An existing file: that file. Otherwise a
        built-in case name (``"paper-air"``, ``"paper-water"``; a trailing ``.toml`` is ignored).

    Returns
    -------
    Case

    Raises
    ------
    CaseError
        If the file does not exist and the name is not built in, if it cannot be read or
        parsed, or if any value is invalid (the message names file, section and key).
    """
    if path_or_name is None:
        path_or_name = DEFAULT_CASE
    path = Path(path_or_name)
    if path.is_file():
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise CaseError(f"cannot read case file {str(path)!r}: {exc}") from None
        return _load_text(text, name=path.stem, source=str(path))
    if path.is_dir():
        raise CaseError(f"case {str(path)!r} is a directory, not a TOML case file")
    key = str(path_or_name)
    key = key[:-5] if key.endswith(".toml") and "/" not in key and "\\" not in key else key
    if key in BUILTIN_CASES:
        return _load_text(BUILTIN_CASES[key], name=key, source=f"built-in:{key}")
    raise CaseError(f"case file {str(path)!r} not found, and it is not a built-in case "
                    f"({', '.join(BUILTIN_CASES)})")
