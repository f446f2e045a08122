"""Local Sphinx extension of the hydrofem docs: pages generated from the code, so they cannot drift.

* The directive ``hydrofem-case-schema`` (MyST: a ```` ```{hydrofem-case-schema} ```` block)
  renders the case-file schema :data:`hydrofem.study.case_file.SCHEMA`: one table of the TOML
  tables (required or not, what each is) and one row per key (``[table] key``, SI unit,
  default, accepted values, meaning), from the same rows that check a case file and write
  the schema comment of the built-in cases.
* At the end of reading, every public name of ``hydrofem.__all__`` and of
  ``hydrofem.errors.__all__`` must have been documented (an API page in docs/api); a name
  added to either without a page is a build warning, hence an error under ``-W``.
* A public constant (``hydrofem.AIR``, ``BOLTZMANN``, ...) is documented by the ``#:`` comment
  where it is defined, not by the docstring of its type ("A Newtonian, incompressible fluid.").
* A plain class shows no "Bases: object" line.
* The summaries of the API tables do not stop at the docstrings' "paper eq." or "Sec.".
"""

from __future__ import annotations

import json

from docutils import nodes
from sphinx.ext import autosummary
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)


def _default_text(default, required) -> str:
    if default is required:
        return "required"
    if default is None:
        return "optional"
    return json.dumps(default).removesuffix(".0")


def _table(header: list[str], rows: list[list[nodes.Node | str]], widths: list[int],
           classes: list[str]) -> nodes.table:
    table = nodes.table(classes=classes)
    group = nodes.tgroup(cols=len(header))
    table += group
    for width in widths:
        group += nodes.colspec(colwidth=width)

    def row_of(cells):
        row = nodes.row()
        for cell in cells:
            entry = nodes.entry()
            entry += nodes.paragraph("", "", *([nodes.Text(cell)] if isinstance(cell, str)
                                               else [cell]))
            row += entry
        return row

    thead = nodes.thead()
    thead += row_of(header)
    group += thead
    tbody = nodes.tbody()
    for cells in rows:
        tbody += row_of(cells)
    group += tbody
    return table


class CaseSchema(SphinxDirective):
    """The case-file schema tables, generated from ``hydrofem.study.case_file``."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        from hydrofem.study import case_file as cf

        self.env.note_dependency(cf.__file__)
        sections = []
        for section, (required, doc) in cf.SECTIONS.items():
            if section is None:
                continue
            sections.append([nodes.literal(text=f"[{section}]"),
                             "required" if required else "optional", doc])
        keys = []
        for key in cf.SCHEMA:
            # named as the error messages name it: "[beam] length", a top-level key bare
            name = key.key if key.section is None else f"[{key.section}] {key.key}"
            accepted = key.check.text  # choices are quoted TOML strings: keep them verbatim
            keys.append([
                nodes.literal(text=name),
                key.unit or "",
                nodes.literal(text=_default_text(key.default, cf.REQUIRED)),
                nodes.literal(text=accepted) if '"' in accepted else accepted,
                key.doc,
            ])
        return [
            _table(["Table", "Required", "What it is"], sections, [12, 10, 60],
                   ["hydrofem-schema"]),
            _table(["Key", "Unit", "Default", "Accepted", "Meaning"], keys,
                   [24, 8, 12, 20, 40], ["hydrofem-schema"]),
        ]


def check_public_names(app, env) -> None:
    """Warn for each public name of ``hydrofem`` or ``hydrofem.errors`` without an API page."""
    import hydrofem
    import hydrofem.errors

    objects = env.get_domain("py").objects
    wanted = [f"hydrofem.{n}" for n in hydrofem.__all__]
    wanted += [f"hydrofem.errors.{n}" for n in hydrofem.errors.__all__]
    missing = [n for n in wanted if n not in objects]
    if missing and "api/index" in env.found_docs:
        logger.warning("public names without an API page (add them to docs/api/index.rst): %s",
                       ", ".join(missing), type="hydrofem", subtype="api")


def constant_docs(app, what, name, obj, options, lines) -> None:
    """A constant's doc is its ``#:`` comment in the hydrofem module that defines it.

    autodoc reads ``#:`` comments only in the module named in the directive; ``hydrofem.AIR``
    is imported into ``hydrofem`` from ``hydrofem.physics.fluid``, so autodoc falls back on
    ``type(AIR).__doc__``, which describes the class, not the constant."""
    if what not in ("data", "attribute") or not name.startswith("hydrofem."):
        return
    if getattr(obj, "__doc__", None) != getattr(type(obj), "__doc__", None):
        return  # an object with a docstring of its own
    import sys

    from sphinx.pycode import ModuleAnalyzer

    attr = name.rpartition(".")[2]
    for modname, module in sorted(sys.modules.items()):
        if not modname.startswith("hydrofem") or getattr(module, attr, lines) is not obj:
            continue
        try:
            comment = ModuleAnalyzer.for_module(modname).find_attr_docs().get(("", attr))
        except Exception:  # noqa: BLE001 - a module without source: look elsewhere
            continue
        if comment:
            lines[:] = list(comment)
            return
    lines[:] = []  # the type's docstring would mislead


# autosummary's table shows a docstring's first sentence, and ends it at the first ". " unless
# the text before is a known abbreviation; the docstrings cite "paper eq. ``eq:gx``", "Sec. II"
# and journals ("J. Appl. Phys.") in their first sentence, so those are abbreviations here too.
autosummary.WELL_KNOWN_ABBREVIATIONS = tuple(autosummary.WELL_KNOWN_ABBREVIATIONS) + (
    " eq.", " eqs.", "(eq.", "(eqs.", " Eq.", " Eqs.", " Sec.", " Fig.", " Ref.", " cf.",
    " J.", " Appl.", " Phys.", " Rev.", " Lett.", " Mech.")


def drop_object_base(app, name, obj, options, bases) -> None:
    """No "Bases: object" line under a plain class (an exception still shows its built-in)."""
    if object in bases:
        bases.remove(object)


def setup(app):
    app.add_directive("hydrofem-case-schema", CaseSchema)
    app.connect("autodoc-process-docstring", constant_docs)
    app.connect("autodoc-process-bases", drop_object_base)
    app.connect("env-check-consistency", check_public_names)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
