"""The README's promises: the Quick start matches CI, and its API example runs as printed."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _blocks(language):
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_quick_start_has_two_commands_and_ci_runs_the_test_one():
    quick = README.split("## Quick start", 1)[1].split("##", 1)[0]
    commands = [line.split("#")[0].strip() for line in _blocks("bash")[0].splitlines()
                if line.strip()]
    assert len(commands) == 2 and commands[0] == "pip install . && hydrofem run"
    assert commands[1] in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "hydrofem run" in quick


def test_api_example_runs(tmp_path, monkeypatch):
    # The first Python block (analytic model) as printed; the FEM block is exercised by
    # tests/test_fem_paper.py with the same calls.
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(_blocks("python")[0], "README.md", "exec"), namespace)  # noqa: S102
    peaks = namespace["spectrum"].peaks()
    assert len(peaks) == 11 and abs(peaks[0].frequency / 1e6 - 2.4854) < 1e-3
    assert namespace["W"][0] == namespace["W"].max()


def test_case_snippet_is_the_built_in_air_case():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib

    from hydrofem.study.case import load_case, parse_case

    snippet = parse_case(tomllib.loads(_blocks("toml")[0]), name="paper-air")
    builtin = load_case("paper-air")
    for field in ("beam", "fluid", "wall_gap", "floor_gaps", "x0", "f_min", "f_max", "n_modes"):
        assert getattr(snippet, field) == getattr(builtin, field), field
    assert dict(snippet.table) == dict(builtin.table) and dict(snippet.fem) == dict(builtin.fem)
