"""Case files (hydrofem.case): schema, validation messages, built-in cases vs geometries/."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hydrofem import AIR, WATER, Fluid
from hydrofem.case import (
    BUILTIN_CASES,
    DEFAULT_CASE,
    CaseError,
    load_case,
    parse_case,
)
from hydrofem.paper import PAPER_BEAM

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

GEOMETRIES = Path(__file__).resolve().parents[1] / "geometries"


def _body(name="paper-air"):
    """A built-in case's TOML without the comment block (so replacements hit the data)."""
    return "\n".join(line for line in BUILTIN_CASES[name].splitlines()
                     if not line.startswith("#"))


def _write(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("name", sorted(BUILTIN_CASES))
def test_geometries_files_equal_builtin_cases(name):
    path = GEOMETRIES / f"{name}.toml"
    with open(path, "rb") as fh:
        assert tomllib.load(fh) == tomllib.loads(BUILTIN_CASES[name])  # no drift
    assert load_case(path) == load_case(name)


def test_default_case_is_paper_air():
    case = load_case(None)
    assert DEFAULT_CASE == "paper-air" == case.name
    assert case.source == "built-in:paper-air"
    assert case.beam == PAPER_BEAM
    assert case.fluid == AIR
    assert case.wall_gap == 10e-6
    assert case.floor_gaps == (10e-6, 2e-6)
    assert case.x0 == (0.5, 0.25)
    assert case.n_modes == 11 and case.temperature == 298.0
    assert case.section == "rectangle"
    assert dict(case.fem) == {"order": 4}
    assert case.table["kind"] == "log"
    f = case.frequencies()
    assert f.size == case.n_frequencies >= 1000
    assert f[0] == pytest.approx(1e5) and f[-1] == pytest.approx(6e7)
    assert f[0] < 0.5e6 and f[-1] > 1.2 * 43.6e6  # all 11 modes, in air and in water


def test_paper_water():
    case = load_case("paper-water")
    assert case.fluid == WATER
    assert case.wall_gap == 5e-6 and case.floor_gaps == (5e-6, 2e-6)
    assert case.x0 == (0.5, 0.25)
    assert load_case("paper-water.toml") == case


def test_case_is_frozen_and_hashable():
    case = load_case(None)
    with pytest.raises(dataclasses.FrozenInstanceError):
        case.x0 = (0.3,)
    with pytest.raises(TypeError):
        case.fem["order"] = 2
    hash(case)


def test_fem_helpers():
    case = load_case(None)
    section = case.fem_section()
    assert (section.width, section.thickness) == (0.9e-6, 93e-9)
    assert [b.floor_gap for b in case.boxes()] == [10e-6, 2e-6]
    circle = dataclasses.replace(case, section="circle").fem_section()
    assert circle.diameter == 0.9e-6


def test_custom_fluid_and_defaults(tmp_path):
    text = _body().replace('preset = "air"', 'density = 1000.0\nviscosity = 1e-3\n'
                                             'name = "wet"\nmean_free_path = 3e-10')
    for key in ("n_modes = 11\n", "temperature = 298.0\n", "n_frequencies = 3000\n"):
        text = text.replace(key, "")
    text = text.replace('name = "paper-air"\n', "")
    text = text.replace("floor_gap = [10e-6, 2e-6]", "floor_gap = 3e-6")
    case = load_case(_write(tmp_path, text, "my-case.toml"))
    assert case.name == "my-case"  # from the file name
    assert case.fluid == Fluid(1000.0, 1e-3, "wet", 3e-10, None)
    assert case.n_modes == 11 and case.temperature == 298.0 and case.n_frequencies == 3000
    assert case.floor_gaps == (3e-6,)


def test_optional_sections(tmp_path):
    text = _body()
    for section in ("[section]", "[fem]", "[table]"):
        start = text.index(section)
        end = text.find("\n[", start + 1)
        text = text[:start] + (text[end:] if end >= 0 else "")
    case = parse_case(tomllib.loads(text))
    assert case.section == "rectangle" and dict(case.fem) == {} and dict(case.table) == {}


@pytest.mark.parametrize("old, new, message", [
    ("floor_gap = [10e-6, 2e-6]", "flor_gap = [10e-6, 2e-6]",
     "unknown key 'flor_gap' in [box]; allowed: floor_gap, wall_gap"),
    ("[beam]", "[bean]", "unknown key 'bean' at the top level; allowed: beam, box,"),
    ('shape = "rectangle"', 'colour = "red"', "unknown key 'colour' in [section]; allowed: shape"),
    ('kind = "log"', 'knd = "log"', "unknown key 'knd' in [table]"),
    ("n_modes = 11", "nmodes = 11", "unknown key 'nmodes' in [spectrum]; allowed: f_max,"),
    ("floor_gap = [10e-6, 2e-6]", "floor_gap = [10e-6, -2e-6]", "[box] floor_gap must be"),
    ("floor_gap = [10e-6, 2e-6]", "floor_gap = [2e-6, 2e-6]", "[box] floor_gap values must be"),
    ("floor_gap = [10e-6, 2e-6]", "floor_gap = []", "[box] floor_gap must list at least one"),
    ("wall_gap = 10e-6", "wall_gap = 0.0", "[box] wall_gap must be a finite number > 0"),
    ("x0 = [0.5, 0.25]", "x0 = [0.5, 1.25]", "[spectrum] x0 must lie in the open interval"),
    ("x0 = [0.5, 0.25]", "x0 = [0.0]", "[spectrum] x0 must lie in the open interval"),
    ("x0 = [0.5, 0.25]", "x0 = [0.5, 0.5]", "[spectrum] x0 values must be distinct"),
    ("length = 40e-6", 'length = "40e-6"', "[beam] length must be a number, got '40e-6'"),
    ("length = 40e-6", "length = -1.0", "[beam] length must be a finite number > 0 (in m)"),
    ("length = 40e-6", "", "missing required key 'length' in [beam]"),
    ("tension = 8.5e-6", "tension = -1.0", "[beam] tension must be a finite number >= 0"),
    ('preset = "air"', 'preset = "helium"', "[fluid] unknown preset 'helium'; allowed: air"),
    ('preset = "air"', 'preset = "air"\ndensity = 1.0', "[fluid] preset cannot be combined"),
    ('preset = "air"', "density = 1.0", "missing required key 'viscosity' in [fluid]"),
    ('preset = "air"', "density = 1.0\nviscosity = 0", "[fluid] viscosity must be a finite"),
    ("f_max = 6e7", "f_max = 1e4", "[spectrum] f_min must be < f_max"),
    ("n_modes = 11", "n_modes = 0", "[spectrum] n_modes must be an integer >= 1"),
    ("n_modes = 11", "n_modes = 2.5", "[spectrum] n_modes must be an integer"),
    ("n_modes = 11", "n_modes = true", "[spectrum] n_modes must be an integer"),
    ("n_frequencies = 3000", "n_frequencies = 1", "[spectrum] n_frequencies must be an integer"),
    ("temperature = 298.0", "temperature = -1.0", "[spectrum] temperature must be a finite"),
    ("re_min = 1e-3", "re_min = 1e3", "[table] re_min must be < re_max"),
    ("n = 41", "n = 2", "[table] n must be an integer >= 4"),
    ('kind = "log"', 'kind = "cheb"', "[table] kind must be one of chebyshev, log"),
    ('shape = "rectangle"', 'shape = "hexagon"', "[section] shape must be one of rectangle,"),
    ("[spectrum]", "[spectrum\n", "invalid TOML"),
])
def test_invalid_values_name_section_and_key(tmp_path, old, new, message):
    text = _body()
    assert old in text
    path = _write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert message in str(info.value)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("section", ["beam", "fluid", "box", "spectrum"])
def test_missing_required_section(section):
    data = tomllib.loads(_body())
    del data[section]
    with pytest.raises(CaseError, match=rf"missing required section \[{section}\]"):
        parse_case(data)


def test_section_must_be_a_table():
    data = tomllib.loads(_body())
    data["box"] = 3
    with pytest.raises(CaseError, match=r"\[box\] must be a table"):
        parse_case(data)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(CaseError, match="not found, and it is not a built-in case"):
        load_case(tmp_path / "nope.toml")
    with pytest.raises(CaseError, match="not found"):
        load_case("paper-fire")
    with pytest.raises(CaseError, match="is a directory"):
        load_case(tmp_path)


def test_case_constructor_validates():
    case = load_case(None)
    with pytest.raises(ValueError, match="x0"):
        dataclasses.replace(case, x0=(0.5, 2.0))
    with pytest.raises(ValueError, match="floor_gap"):
        dataclasses.replace(case, floor_gaps=())
    with pytest.raises(ValueError, match="section shape"):
        dataclasses.replace(case, section="ellipse")
    with pytest.raises(ValueError, match="beam"):
        dataclasses.replace(case, beam=None)
    assert dataclasses.replace(case, x0=0.3).x0 == (0.3,)
    np.testing.assert_allclose(dataclasses.replace(case, n_frequencies=3).frequencies(),
                               [1e5, np.sqrt(1e5 * 6e7), 6e7])
