"""Build the tutorial as an HTML book: every notebook executed, with its figures, videos and tables, offline.

    .venv/bin/python book/build.py                  # full mode (the notebooks' full budgets) into _build/book/html
    .venv/bin/python book/build.py --fast           # fast mode (TACTILE_TUTORIAL_FAST=1), as the tests run them
    .venv/bin/python book/build.py --execute 05 08  # execute only these; the other chapters show no outputs

Then read it: ``.venv/bin/python -m http.server -d _build/book/html 8000`` and open http://127.0.0.1:8000, or
open ``_build/book/html/index.html`` as a file.

The stack is Sphinx with MyST-NB and the book theme (pinned in environment.txt), and MathJax 3 from the
sphinx-mathjax-offline package: once they are installed, nothing is fetched from the internet, at build time
or at read time.

**Execution is cached** (jupyter-cache, under ``_build/book/cache``): a notebook whose code is unchanged is
not executed again. The cache is keyed by the mode and by the content of everything a notebook's outputs may
depend on besides its own code (``input_files``: the package, ``assets/``, ``sweeps/``, the pins, ...), so a
change to the library executes every notebook again rather than showing stale outputs.

**A cell that raises fails the build**, naming the notebook and printing the cell and its traceback; no page
is written, and the book built before stays as it was.

The book's pages: the README as the home page, one chapter per notebook grouped in the parts their first cells
name, the notes a reader needs (``REFERENCE``) and the API of the student-facing library (one page per part of
``tactile_tutorial``; the lab machinery stays out). ``pages()`` lists them; the browser test counts them.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
OUT = ROOT / "_build" / "book"

REFERENCE = [
    "docs/extending",   # your own object, sensor design, reward term or observation slice
    "docs/why",         # why each choice: the measurements behind the defaults
    "docs/lab_log",     # what was tried, measured per variant
    "docs/bad_inputs",  # the bad inputs tried and the error each gives
]
"""the notes a reader needs, in the book's reference section (docs/notebook_style.md is for authors)."""

API_PARTS = {
    "basics": ("The basics", ["config", "checks", "seeds", "extras"]),
    "touch": ("touch: the taxel in MuJoCo", None),
    "show": ("show: pictures", None),
    "grasp": ("grasp: the grasping task", None),
    "learn": ("learn: learning to grasp and the paper's experiment", None),
    "exercises": ("exercises: the notebooks' checkers", None),
}
"""one API page per part of the package (None: every module of the subpackage); ``lab`` stays out."""

STAMP = ".tactile_tutorial_book"
"""the file that marks a folder as a build folder, which a build may clear (any other folder is refused)."""

PART_LINE = re.compile(r"^\*\*(Start here|Part [IVX]+ · [^*]+)\*\*", re.M)


class BookError(Exception):
    """A book that cannot be built as asked: the message says what and why."""


def notebooks(notebook_dir: Path) -> list[Path]:
    found = sorted(notebook_dir.glob("[0-9][0-9]_*.ipynb"))
    if not found:
        raise BookError(f"notebook_dir={str(notebook_dir)!r}: no notebook NN_topic.ipynb in it")
    return found


def part_of(path: Path) -> str:
    """The part a notebook's first cell names (``**Part II · The grasping task**``, or ``**Start here**``)."""
    try:
        cells = json.loads(path.read_text())["cells"]
        first = "".join(cells[0]["source"])
    except (OSError, ValueError, KeyError, IndexError, TypeError) as error:
        raise BookError(f"{path.name}: not a notebook with a first cell ({error})") from None
    match = PART_LINE.search(first)
    if not match:
        raise BookError(f"{path.name}: its first cell names no part (a line starting **Part I · ...** or "
                        f"**Start here**, docs/notebook_style.md)")
    return match.group(1)


def api_modules() -> dict[str, list[str]]:
    """Per API page, the modules it documents, found in the package (a new module appears by itself)."""
    import pkgutil

    import tactile_tutorial

    pages = {}
    for part, (_, listed) in API_PARTS.items():
        if listed is not None:
            pages[part] = [f"tactile_tutorial.{name}" for name in listed]
            continue
        package = __import__(f"tactile_tutorial.{part}", fromlist=["_"])
        pages[part] = [f"tactile_tutorial.{part}"] + sorted(
            info.name for info in pkgutil.iter_modules(package.__path__, f"tactile_tutorial.{part}.")
            if not info.name.rsplit(".", 1)[-1].startswith("_"))
    covered = {name for names in pages.values() for name in names}
    top = {f"tactile_tutorial.{info.name}" for info in pkgutil.iter_modules(tactile_tutorial.__path__)
           if not info.name.startswith("_") and info.name != "lab"}
    missing = sorted(name for name in top if name not in covered and not any(n.startswith(name + ".") for n in covered))
    if missing:
        raise BookError(f"API_PARTS leaves out {missing}: add each to a page (book/build.py)")
    return pages


REFERENCE_PAGES = [*REFERENCE, *(f"api/{part}" for part in API_PARTS)]
"""the pages after the chapters: the notes, then the API pages."""


def pages(notebook_dir: Path = ROOT / "notebooks") -> list[str]:
    """Every page of the book, by its document name: the home page, the chapters, the reference, the API."""
    return ["index", *(f"notebooks/{path.stem}" for path in notebooks(notebook_dir)), *REFERENCE_PAGES]


def _toctree(caption: str, entries: list[str]) -> str:
    return "```{toctree}\n:caption: " + caption + "\n:hidden:\n:maxdepth: 2\n\n" + "\n".join(entries) + "\n```\n"


def index_page(notebook_dir: Path) -> str:
    """The home page: the README, then the contents in the notebooks' parts, then the reference."""
    readme = (ROOT / "README.md").read_text()
    parts: dict[str, list[str]] = {}
    for path in notebooks(notebook_dir):
        parts.setdefault(part_of(path), []).append(f"notebooks/{path.stem}")
    trees = [_toctree(part, entries) for part, entries in parts.items()]
    trees.append(_toctree("Reference", REFERENCE_PAGES))
    return readme.rstrip() + "\n\n" + "\n".join(trees)


def api_page(part: str, modules: list[str]) -> str:
    title = API_PARTS[part][0]
    body = [f"# API · {title}\n", "The docstrings of the modules below (`help()` shows the same text).\n"]
    for module in modules:
        body.append(f"## `{module}`\n\n```{{eval-rst}}\n.. automodule:: {module}\n   :members:\n"
                    f"   :show-inheritance:\n```\n")
    return "\n".join(body)


NOT_INPUTS = {".git", ".venv", ".ci", "_build", "build", "runs", "notebooks", "docs", "tests", "book", "README.md"}
"""what a notebook's outputs cannot depend on: prose, tests, this book's own files, build and run folders (the
notebooks' code is in jupyter-cache's own key)."""


def input_files(root: Path = ROOT) -> list[Path]:
    """Every file a notebook may read besides itself: the package, ``assets/``, ``sweeps/``, the pins, the
    benchmarks ... (all of the checkout but ``NOT_INPUTS``, hidden files and caches)."""
    files = []
    for top in sorted(root.iterdir()):
        if top.name in NOT_INPUTS or top.name.startswith(".") or top.name.endswith(".egg-info"):
            continue
        candidates = [top] if top.is_file() else sorted(top.rglob("*"))
        files += [path for path in candidates if path.is_file() and "__pycache__" not in path.parts
                  and not any(part.startswith(".") for part in path.relative_to(root).parts)]
    return files


def inputs_digest(notebook_dir: Path, root: Path = ROOT) -> str:
    """A digest of ``input_files`` (names and contents) and of where the notebooks are."""
    digest = hashlib.sha256()
    for path in input_files(root):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(str(Path(notebook_dir).resolve()).encode())
    return digest.hexdigest()[:16]


def stage(source: Path, notebook_dir: Path) -> None:
    """The Sphinx source folder: the generated home and API pages, links to the notebooks, docs and assets."""
    if source.exists():
        shutil.rmtree(source)
    source.mkdir(parents=True)
    (source / "notebooks").symlink_to(notebook_dir.resolve(), target_is_directory=True)
    (source / "docs").symlink_to(ROOT / "docs", target_is_directory=True)
    (source / "assets").symlink_to(ROOT / "assets", target_is_directory=True)
    (source / "index.md").write_text(index_page(notebook_dir))
    (source / "api").mkdir()
    for part, modules in api_modules().items():
        (source / "api" / f"{part}.md").write_text(api_page(part, modules))


TIMEOUT = 3600
"""seconds a cell may run (the longest, notebook 08's evaluations in full mode, take about a minute)."""


def execute_notebooks(staged: list[Path], cache_path: Path, jobs: int, timings_path: Path,
                      quiet: bool = False) -> list[str]:
    """Execute the staged notebooks the cache does not hold, ``jobs`` at a time, into the cache that MyST-NB then
    reads (so Sphinx executes nothing itself). Each runs in its folder, as in JupyterLab, with the environment
    of this process; the longest (by the last build's times) start first. A cell that raises stops the build.
    Returns the names of the notebooks it executed."""
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    from jupyter_cache import get_cache
    from jupyter_cache.cache.main import CacheBundleIn
    from jupyter_cache.executors.utils import single_nb_execution

    sys.path.insert(0, str(BOOK))
    try:
        from book_ext import read_notebook
    finally:
        sys.path.remove(str(BOOK))
    cache = get_cache(str(cache_path))
    todo = []
    for path in staged:
        notebook = read_notebook(path.read_text())
        try:
            cache.match_cache_notebook(notebook)
        except KeyError:
            todo.append((path, notebook))
    timings = json.loads(timings_path.read_text()) if timings_path.is_file() else {}
    if all(path.name in timings for path, _ in todo):
        todo.sort(key=lambda item: -timings[item[0].name])
    else:                          # no times yet: the largest notebooks first (notebook 08, the longest, is one)
        todo.sort(key=lambda item: -item[0].stat().st_size)
    say = (lambda message: None) if quiet else (lambda message: print(message, flush=True))
    say(f"executing {len(todo)} of {len(staged)} notebooks ({len(staged) - len(todo)} cached), {jobs} at a time")

    def run(item):
        path, notebook = item
        try:   # meta_override=False: a notebook's own metadata cannot allow errors or change the timeout
            result = single_nb_execution(notebook, cwd=str(path.parent), timeout=TIMEOUT, allow_errors=False,
                                         meta_override=False)
        except Exception as error:   # the kernel died, or could not start: not a cell's error, but as fatal
            return path, None, f"{type(error).__name__}: {error}"
        return path, result, (result.exc_string if result.err is not None else None)

    failed, executed, queue, running = None, [], list(todo), set()
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        while queue or running:
            while queue and len(running) < jobs:     # a notebook starts only while none has failed
                running.add(pool.submit(run, queue.pop(0)))
            done, running = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                path, result, error = future.result()
                if error is not None:
                    failed = failed or (path, error)
                    queue.clear()                    # what runs already finishes (and is cached); nothing new starts
                    continue
                cache.cache_notebook_bundle(CacheBundleIn(result.nb, str(path), data={"execution_seconds": result.time}),
                                            check_validity=False, overwrite=True)
                timings[path.name] = round(result.time, 1)
                executed.append(path.name)
                say(f"  executed {path.name} in {result.time:.0f} s ({len(executed)}/{len(todo)})")
    timings_path.parent.mkdir(parents=True, exist_ok=True)
    timings_path.write_text(json.dumps(timings, indent=1, sort_keys=True) + "\n")
    if failed is not None:
        path, error = failed
        raise BookError(f"{path.name}: a cell raised, so the book did not build (the cell and its traceback "
                        f"follow; no page was written):\n{error}")
    return executed


def build(out: Path = OUT, fast: bool = False, execute: list[str] | None = None,
          notebook_dir: Path = ROOT / "notebooks", quiet: bool = False, jobs: int = 1) -> Path:
    """Build the book into ``out / "html"`` and return that folder; a failed build raises BookError."""
    notebook_dir = Path(notebook_dir)
    found = notebooks(notebook_dir)
    numbers = [path.name[:2] for path in found]
    if execute is not None:
        unknown = [n for n in execute if n not in numbers]
        if unknown:
            raise BookError(f"execute={unknown}: no such notebook; allowed: {numbers}")
    if not isinstance(jobs, int) or isinstance(jobs, bool) or not 1 <= jobs <= (os.cpu_count() or 1):
        raise BookError(f"jobs={jobs!r}: the notebooks executed at once, an integer from 1 to this machine's "
                        f"{os.cpu_count()} cores")
    out = Path(out)
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / STAMP).is_file())):
        raise BookError(f"out={str(out)!r}: exists and is not a book's build folder (no {STAMP} in it), and a build "
                        f"replaces the folders in it; choose a new or empty folder (or delete this one)")
    out.mkdir(parents=True, exist_ok=True)
    (out / STAMP).write_text("a build folder of book/build.py: it replaces source/, html/ and doctrees/ here\n")
    mode = "fast" if fast else "full"
    source, html, doctrees = out / "source", out / "html", out / "doctrees"
    new_html = out / "html.partial"         # the previous book stays in html/ until this one is whole
    for stale in (new_html, out / "jupyter_execute", doctrees):
        if stale.exists():
            shutil.rmtree(stale)
    cache_root = out / "cache"
    cache = cache_root / f"{mode}-{inputs_digest(notebook_dir)}"
    if cache_root.exists():          # caches of this mode for other inputs are stale: drop them
        for old in cache_root.glob(f"{mode}-*"):
            if old != cache:
                shutil.rmtree(old)
    stage(source, notebook_dir)
    skipped = [] if execute is None else [f"notebooks/{p.name}" for p in found if p.name[:2] not in execute]
    settings = {"cache": str(cache), "mode": mode, "not_executed": skipped}
    fast_flag = "1" if fast else "0"
    env = dict(os.environ, TACTILE_TUTORIAL_FAST=fast_flag, TACTILE_TUTORIAL_BOOK_SETTINGS=json.dumps(settings),
               PYTHONHASHSEED="0")
    started = time.monotonic()
    before = os.environ.get("TACTILE_TUTORIAL_FAST")
    os.environ["TACTILE_TUTORIAL_FAST"] = fast_flag        # the kernels inherit the mode
    try:
        executed = execute_notebooks([source / "notebooks" / p.name for p in found if f"notebooks/{p.name}" not in skipped],
                                     cache, jobs, cache_root / f"timings-{mode}.json", quiet=quiet)
    finally:
        if before is None:
            del os.environ["TACTILE_TUTORIAL_FAST"]
        else:
            os.environ["TACTILE_TUTORIAL_FAST"] = before
    executed_seconds = time.monotonic() - started
    # -E: read every page again (their outputs come from the cache), so no page keeps outputs of older inputs;
    # -W --keep-going: any warning (a broken link, a failed cell) fails the build after listing them all.
    # -q: only Sphinx's warnings and errors (this script says what it executes).
    command = [sys.executable, "-m", "sphinx", "-b", "html", "-E", "-W", "--keep-going", "-q", "-c", str(BOOK),
               "-d", str(doctrees), str(source), str(new_html)]
    result = subprocess.run(command, env=env, cwd=ROOT)
    if result.returncode != 0:
        shutil.rmtree(new_html, ignore_errors=True)      # no half-built book is left behind
        raise BookError(f"the book did not build: Sphinx exited with {result.returncode} (its warnings above say "
                        f"why); {html} is as it was")
    seconds = time.monotonic() - started
    (new_html / "build.json").write_text(json.dumps(
        {"mode": mode, "seconds": round(seconds, 1), "executing_seconds": round(executed_seconds, 1), "jobs": jobs,
         "executed": executed, "pages": pages(notebook_dir), "not_executed": skipped}, indent=1) + "\n")
    if html.exists():
        old_html = out / "html.old"
        shutil.rmtree(old_html, ignore_errors=True)
        html.rename(old_html)
        new_html.rename(html)
        shutil.rmtree(old_html)
    else:
        new_html.rename(html)
    return html


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], prog="book/build.py")
    parser.add_argument("--fast", action="store_true", help="fast mode: the notebooks' small budgets")
    parser.add_argument("--execute", nargs="+", metavar="NN",
                        help="execute only these notebooks (by number); the others are pages without outputs")
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), metavar="N",
                        help="execute N notebooks at once (default: 2, or 1 on a one-core machine)")
    parser.add_argument("--out", type=Path, default=OUT, help=f"build folder (default: {OUT.relative_to(ROOT)})")
    parser.add_argument("--notebook-dir", type=Path, default=ROOT / "notebooks", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    started = time.monotonic()
    try:
        html = build(args.out, fast=args.fast, execute=args.execute, notebook_dir=args.notebook_dir,
                     jobs=args.jobs)
    except BookError as error:
        print(f"book/build.py: {error}", file=sys.stderr)
        return 1
    minutes = (time.monotonic() - started) / 60
    print(f"\nThe book ({'fast' if args.fast else 'full'} mode, {len(pages(args.notebook_dir))} pages) is in "
          f"{html} ({minutes:.1f} min). Read it:\n  .venv/bin/python -m http.server -d {html} 8000   "
          f"# then open http://127.0.0.1:8000\nor open {html / 'index.html'} as a file.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
