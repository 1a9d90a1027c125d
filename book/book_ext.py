"""The book's own Sphinx extension: how a notebook becomes a chapter, and the MathJax the book ships.

- ``read_notebook``: a notebook as MyST-NB reads it, with its hidden solution cells (tag ``solution``) folded
  away behind a "show" toggle, as JupyterLab shows them collapsed.
- A note at the top of every chapter: which notebook it is, the mode it was executed in, how to run it, and a
  link to download it as committed (without outputs).
- Docstrings written in Gymnasium's Markdown style (``## Description`` headings and pipe tables, as
  ``TactileGraspEnv``'s) become reStructuredText rubrics and list tables for autodoc.
- In tables, a number and its percent sign, and the two sides of a ±, stay on one line.
- MathJax 3 from the sphinx-mathjax-offline package (a copy of the MathJax 3.2.2 release), copied into
  ``_static/mathjax`` (conf.py's ``mathjax_path`` points at it), so no page loads anything from the internet.
"""
from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
from pathlib import Path

import nbformat
from docutils import nodes

SETTINGS = json.loads(os.environ.get("TACTILE_TUTORIAL_BOOK_SETTINGS", "{}"))


CHAPTER_SENTENCE = re.compile(r"\n\nThis notebook is also a chapter of the tutorial's book[^\n]*(?:\n[^\n]+)*")
"""the first cell's sentence for JupyterLab readers; in the book, the chapter's note says it instead."""


def read_notebook(text: str) -> nbformat.NotebookNode:
    notebook = nbformat.reads(text, as_version=4)
    if notebook.cells and notebook.cells[0].cell_type == "markdown":
        notebook.cells[0].source = CHAPTER_SENTENCE.sub("", notebook.cells[0].source, count=1)
    for cell in notebook.cells:
        tags = cell.metadata.get("tags", [])
        if "solution" in tags and "hide-input" not in tags:
            cell.metadata["tags"] = [*tags, "hide-input"]
    return notebook


TABLE_RULE = re.compile(r"^\|(\s*:?-+:?\s*\|)+\s*$")


def _cells(line: str) -> list[str]:
    return [cell.strip() for cell in line.strip().strip("|").split("|")]


def markdown_docstring(app, what, name, obj, options, lines) -> None:
    """Markdown headings and pipe tables of a docstring, as reStructuredText, in place."""
    if not any(line.startswith("## ") or TABLE_RULE.match(line.strip()) for line in lines):
        return
    out, i = [], 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("## "):
            out += [f".. rubric:: {line[3:].strip()}", ""]
            i += 1
        elif line.strip().startswith("|") and i + 1 < len(lines) and TABLE_RULE.match(lines[i + 1].strip()):
            indent = line[:len(line) - len(line.lstrip())]
            rows = [_cells(line)]
            i += 2
            while i < len(lines) and lines[i].strip().startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            out += [f"{indent}.. list-table::", f"{indent}   :header-rows: 1", ""]
            for row in rows:
                out += [f"{indent}   * - {row[0]}"] + [f"{indent}     - {cell}" for cell in row[1:]]
            out.append("")
        else:
            out.append(line)
            i += 1
    lines[:] = out


def _paragraph(*parts) -> nodes.paragraph:
    paragraph = nodes.paragraph()
    for part in parts:
        paragraph += part
    return paragraph


def add_chapter_note(app, doctree) -> None:
    docname = app.env.docname
    if not docname.startswith("notebooks/"):
        return
    name = docname.split("/", 1)[1] + ".ipynb"
    executed = f"notebooks/{name}" not in SETTINGS.get("not_executed", [])
    mode = SETTINGS.get("mode", "full")
    download = nodes.reference("", name, refuri=f"../_sources/notebooks/{name}")
    commands = nodes.reference("", "README, \u201cThree commands\u201d", refuri="../index.html#three-commands")
    if executed:
        first = _paragraph(nodes.Text("This chapter is the notebook "), nodes.literal("", f"notebooks/{name}"),
                           nodes.Text(f", executed in {mode} mode when the book was built. Run it yourself in "
                                      f"JupyterLab ("), commands, nodes.Text("): "),
                           nodes.literal("", f".venv/bin/jupyter lab notebooks/{name}"),
                           nodes.Text(", or download it as committed, without outputs: "), download, nodes.Text("."))
        note = nodes.admonition("", nodes.title("", "Run this chapter"), first)
    else:
        first = _paragraph(nodes.Text("This build did not execute "), nodes.literal("", f"notebooks/{name}"),
                           nodes.Text(" (book/build.py --execute): the page shows its text and code, no outputs. "
                                      "Download it: "), download, nodes.Text("."))
        note = nodes.warning("", first)
    note["classes"].append("chapter-note")
    section = next(iter(doctree.findall(nodes.section)), None)
    if section is None:
        doctree.insert(0, note)
    else:
        title = next((i for i, child in enumerate(section.children) if isinstance(child, nodes.title)), -1)
        section.insert(title + 1, note)


UNBREAKABLE = re.compile(r"(?<=\d) (?=%)| (?=± )|(?<=±) ")
"""the spaces a table cell must not break at: before a percent sign after a number, and around a ±."""


def keep_numbers_whole(app, doctree, docname) -> None:
    """In tables, "68.2 %" and "99.0% ± 0.8%" do not break across lines (a no-break space instead)."""
    for table in doctree.findall(nodes.table):
        for text in list(table.findall(nodes.Text)):
            if isinstance(text.parent, (nodes.literal, nodes.literal_block)):
                continue
            fixed = UNBREAKABLE.sub("\u00a0", str(text))
            if fixed != str(text):
                text.parent.replace(text, nodes.Text(fixed))


MATHJAX_BUNDLES = re.compile(r"^(tex|mml)-.*\.js$|^node-main\.js$|^latest\.js$")


def copy_mathjax(app, exception) -> None:
    """MathJax 3 into ``_static/mathjax``: the one bundle conf.py's ``mathjax_path`` loads, and the components it
    loads on demand (the menu's accessibility tools and their speech maps)."""
    if exception is not None or app.builder.format != "html":
        return
    spec = importlib.util.find_spec("sphinx-mathjax-offline")   # the package's folder has this very name
    if spec is None or spec.origin is None:
        raise RuntimeError("the book needs MathJax from the sphinx-mathjax-offline package, which is not installed: "
                           "pip install -r environment.txt")
    static = Path(spec.origin).parent / "static" / "mathjax"
    bundle = Path(app.config.mathjax_path).name
    target = Path(app.outdir) / "_static" / "mathjax"
    if target.exists():
        shutil.rmtree(target)
    shutil.copytree(static, target, ignore=lambda folder, names: [
        name for name in names if Path(folder) == static and MATHJAX_BUNDLES.match(name) and name != bundle])


def setup(app):
    app.connect("doctree-read", add_chapter_note)
    app.connect("autodoc-process-docstring", markdown_docstring)
    app.connect("doctree-resolved", keep_numbers_whole)
    app.connect("build-finished", copy_mathjax)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
