"""The README's and the docs' promises: the Quick start matches CI, and every code example runs.

The README keeps the Quick start and a short API example; the rest of the examples live in the
docs pages (docs/getting-started.md, docs/user/*.md). Their ``{code-cell}`` blocks are executed by
the docs build (myst-nb) and, here, by the quick suite; their plain ``python`` blocks (FEM
tables, whole studies) are executed here by a ``slow`` test, as printed.
"""

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
README = (ROOT / "README.md").read_text(encoding="utf-8")
#: The pages whose code examples are user-facing (the theory and validation pages have none).
EXAMPLE_PAGES = sorted([DOCS / "getting-started.md", *(DOCS / "user").glob("*.md")])


def _blocks(language, text=README):
    return re.findall(rf"^```{language}\n(.*?)^```", text, flags=re.S | re.M)


def _page(path):
    return path.read_text(encoding="utf-8")


def _code_cells(text):
    """The sources of a MyST-NB page's ``{code-cell}`` blocks, without their option lines."""
    cells = re.findall(r"^```\{code-cell\}[^\n]*\n(.*?)^```", text, flags=re.S | re.M)
    return [re.sub(r"\A(?::[^\n]*\n)+", "", cell) for cell in cells]


def _run(sources, name):
    namespace = {"__name__": "__main__"}
    for source in sources:
        exec(compile(source, name, "exec"), namespace)  # noqa: S102
    return namespace


def test_quick_start_has_two_commands_and_ci_runs_the_test_one():
    quick = README.split("## Quick start", 1)[1].split("##", 1)[0]
    commands = [line.split("#")[0].strip() for line in _blocks("bash")[0].splitlines()
                if line.strip()]
    assert len(commands) == 2 and commands[0] == "pip install . && hydrofem run"
    assert commands[1] in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "hydrofem run" in quick
    # the getting-started page shows the same two commands, character for character
    assert _blocks("bash")[0] in _blocks("bash", _page(DOCS / "getting-started.md"))


def test_api_example_runs(tmp_path, monkeypatch):
    # The README's Python block (analytic model) as printed.
    monkeypatch.chdir(tmp_path)
    namespace = _run([_blocks("python")[0]], "README.md")
    peaks = namespace["spectrum"].peaks()
    assert len(peaks) == 11 and abs(peaks[0].frequency / 1e6 - 2.4854) < 1e-3
    assert namespace["W"][0] == namespace["W"].max()


def test_case_snippet_is_the_built_in_air_case():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib

    from hydrofem.study.case import load_case, parse_case

    toml = _blocks("toml", _page(DOCS / "user" / "case-files.md"))[0]
    snippet = parse_case(tomllib.loads(toml), name="paper-air")
    builtin = load_case("paper-air")
    for field in ("beam", "fluid", "wall_gap", "floor_gaps", "x0", "f_min", "f_max", "n_modes"):
        assert getattr(snippet, field) == getattr(builtin, field), field
    assert dict(snippet.table) == dict(builtin.table) and dict(snippet.fem) == dict(builtin.fem)


def test_units_snippet_parses():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib

    from hydrofem.study.case_file import ROWS

    data = tomllib.loads(_blocks("toml", _page(DOCS / "user" / "fluids-and-units.md"))[0])
    assert ROWS["box"]["wall_gap"].parse(data["box"]["wall_gap"]) == pytest.approx(10e-6)
    assert ROWS["box"]["floor_gap"].parse(data["box"]["floor_gap"]) == \
        pytest.approx((10e-6, 2e-6, 5e-7))
    assert ROWS["spectrum"]["f_max"].parse(data["spectrum"]["f_max"]) == pytest.approx(6e7)


@pytest.mark.parametrize("page", [p for p in EXAMPLE_PAGES if _code_cells(_page(p))],
                         ids=lambda p: p.name)
def test_docs_code_cells_run(page, tmp_path, monkeypatch):
    # The cells the docs build executes, in page order, in one namespace (a page is a notebook).
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    _run(_code_cells(_page(page)), str(page.relative_to(ROOT)))


def test_every_example_page_is_executed_or_listed():
    # A page with Python examples is either a MyST-NB notebook (its cells run in the build) or
    # has plain python blocks, which test_docs_python_blocks_run executes; nothing else.
    for page in EXAMPLE_PAGES:
        text = _page(page)
        if _code_cells(text):
            assert text.startswith("---\nfile_format: mystnb\n"), page.name


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in EXAMPLE_PAGES if _blocks("python", _page(p))],
                         ids=lambda p: p.name)
def test_docs_python_blocks_run(page, tmp_path, monkeypatch):
    # The FEM examples (tables, whole studies) as printed, block after block in one namespace,
    # on the session's private Gamma cache (tests/conftest.py).
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    assert os.environ["HYDROFEM_CACHE_DIR"]
    namespace = _run(_blocks("python", _page(page)), str(page.relative_to(ROOT)))
    if "spectrum" in namespace and hasattr(namespace["spectrum"], "peaks"):
        assert len(namespace["spectrum"].peaks()) == 11
    if "ds" in namespace:
        assert "peak_frequency" in namespace["ds"]
