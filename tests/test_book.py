"""The book (book/build.py): built offline, one page per notebook plus the front matter, checked in a real browser.

The browser test serves a built book on 127.0.0.1 and opens every page in headless Chromium (the system's, through
Playwright). Which book: the folder ``TACTILE_TUTORIAL_BOOK`` names (CI builds the whole book in full mode with the
README's book command and points this test at it), else a fast-mode build made here that executes the notebooks
``SUITE_EXECUTES`` (the other chapters are pages without outputs), so the suite stays short. Without a Chromium
the browser test is skipped, unless ``TACTILE_TUTORIAL_REQUIRE_BROWSER=1`` (CI sets it) makes that a failure.
Screenshots of every page go to ``TACTILE_TUTORIAL_BOOK_SCREENSHOTS`` (default: ``screenshots`` beside the book's
``html`` folder).
"""
from __future__ import annotations

import functools
import http.server
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import threading
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
SUITE_EXECUTES = ["00", "01", "05", "09"]
"""the notebooks the suite's own fast-mode book executes: a first touch on video, the math, the hand on video and
the pads' images, the design comparison."""
SEARCH_WORD = "Robotiq"
"""a word of notebook 05 (its hand is after the Robotiq 3-Finger Gripper) that the book's search must find there."""

FEATURED = {
    "notebooks/05_hand_and_objects": ("5. The same error twice", "video"),
    "notebooks/08_comparative_experiment": ("4. The table", "table"),
    "notebooks/09_sensor_designs": ("8. Worth to the grasp", "table"),
}
"""pages whose one output a screenshot of its own shows: (the section heading's start, the element after it)."""

spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
book_build = importlib.util.module_from_spec(spec)
spec.loader.exec_module(book_build)


# ------------------------------------------------------------------------------------------------ the pages
def test_the_pages_are_the_notebooks_and_the_front_matter():
    pages = book_build.pages()
    chapters = [page for page in pages if page.startswith("notebooks/")]
    assert chapters == [f"notebooks/{path.stem}" for path in NOTEBOOKS]
    front = [page for page in pages if not page.startswith("notebooks/")]
    assert front == ["index", *book_build.REFERENCE, *(f"api/{part}" for part in book_build.API_PARTS)]
    assert len(pages) == len(set(pages)) == len(chapters) + len(front)
    for page in book_build.REFERENCE:
        assert (ROOT / f"{page}.md").is_file(), page


def test_the_contents_follow_the_parts_the_notebooks_name():
    index = book_build.index_page(ROOT / "notebooks")
    assert index.startswith((ROOT / "README.md").read_text().rstrip())
    captions = re.findall(r":caption: (.+)", index)
    assert captions == ["Start here", "Part I · The taxel in MuJoCo", "Part II · The grasping task",
                        "Part III · Learning to grasp: the paper's experiment", "Part IV · Beyond the paper",
                        "Reference"]
    part_one = index.split(":caption: Part I ·")[1].split("```")[0]
    assert re.findall(r"notebooks/(\d\d)_", part_one) == ["01", "02", "03", "04"]


def test_every_notebook_says_it_is_a_book_chapter():
    for path in NOTEBOOKS:
        first = "".join(json.loads(path.read_text())["cells"][0]["source"])
        assert "also a chapter of the tutorial's book" in first and "book/build.py" in first, path.name


def test_every_module_outside_the_lab_has_an_api_page():
    modules = {name for names in book_build.api_modules().values() for name in names}
    assert "tactile_tutorial.grasp.env" in modules and "tactile_tutorial.touch.pads" in modules
    assert not any(name.startswith("tactile_tutorial.lab") for name in modules)


def test_the_markdown_docstring_of_the_env_becomes_rubrics_and_tables():
    sys.path.insert(0, str(ROOT / "book"))
    try:
        import book_ext
    finally:
        sys.path.remove(str(ROOT / "book"))
    lines = ["Intro.", "", "## Action Space", "", "| index | action |", "|---|---|", "| 0-2 | hand ``x`` |",
             "| 3 | yaw |", "", "After."]
    book_ext.markdown_docstring(None, "class", "x", None, {}, lines)
    assert ".. rubric:: Action Space" in lines and ".. list-table::" in lines
    assert "   * - 0-2" in lines and "     - hand ``x``" in lines and not any(line.startswith("|") for line in lines)
    plain = ["A |y| value.", "", "More."]
    book_ext.markdown_docstring(None, "function", "x", None, {}, plain)
    assert plain == ["A |y| value.", "", "More."]          # no heading, no table: left alone


def test_bad_arguments_are_refused_by_name(tmp_path):
    with pytest.raises(book_build.BookError, match=r"execute=\['99'\]: no such notebook; allowed: \['00'"):
        book_build.build(tmp_path / "out", fast=True, execute=["99"])
    with pytest.raises(book_build.BookError, match="notebook_dir=.*no notebook"):
        book_build.build(tmp_path / "out", fast=True, notebook_dir=tmp_path)
    assert not (tmp_path / "out").exists()
    with pytest.raises(book_build.BookError, match="jobs=0: .* an integer from 1"):
        book_build.build(tmp_path / "out", fast=True, jobs=0)
    mine = tmp_path / "mine"
    (mine / "source").mkdir(parents=True)
    (mine / "source" / "thesis.tex").write_text("not the book's")
    with pytest.raises(book_build.BookError, match="exists and is not a book's build folder"):
        book_build.build(mine, fast=True, execute=["00"])
    assert (mine / "source" / "thesis.tex").read_text() == "not the book's"       # nothing of it was removed


def test_a_cell_that_raises_fails_the_build_and_leaves_no_book(tmp_path):
    notebooks = tmp_path / "notebooks"
    shutil.copytree(ROOT / "notebooks", notebooks, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    broken = json.loads((notebooks / "00_setup.ipynb").read_text())
    broken["cells"].insert(1, {"cell_type": "code", "execution_count": None, "id": "broken", "metadata": {},
                               "outputs": [], "source": ["raise RuntimeError('broken on purpose')"]})
    (notebooks / "00_setup.ipynb").write_text(json.dumps(broken, indent=1))
    out = tmp_path / "out"
    # one at a time, the broken one first (the largest file), two more queued behind it: neither starts
    result = subprocess.run([sys.executable, str(ROOT / "book" / "build.py"), "--fast", "--execute", "00", "02", "09",
                             "--jobs", "1", "--notebook-dir", str(notebooks), "--out", str(out)],
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 1, (result.stdout + result.stderr)[-3000:]
    assert "00_setup.ipynb: a cell raised, so the book did not build" in result.stderr, result.stderr[-3000:]
    assert "broken on purpose" in result.stderr and "raise RuntimeError" in result.stderr, result.stderr[-3000:]
    assert not (out / "html").exists() and not (out / "html.partial").exists()
    assert "executed 02" not in result.stdout and "executed 09" not in result.stdout


# ------------------------------------------------------------------------------------------- a built book
@pytest.fixture(scope="module")
def book(tmp_path_factory) -> Path:
    named = os.environ.get("TACTILE_TUTORIAL_BOOK")
    if named:
        html = Path(named).resolve()
        assert (html / "build.json").is_file(), f"TACTILE_TUTORIAL_BOOK={named!r}: no built book there"
        return html
    return book_build.build(tmp_path_factory.mktemp("book"), fast=True, execute=SUITE_EXECUTES, quiet=True)


def test_the_book_has_a_page_per_notebook_and_front_matter(book):
    built = json.loads((book / "build.json").read_text())
    for page in book_build.pages():
        assert (book / f"{page}.html").is_file(), page
    index = (book / "index.html").read_text()
    assert "book/build.py" in index and "Read the tutorial as a book" in index      # the README, as it is now
    chapters = sorted(path.stem for path in (book / "notebooks").glob("*.html"))
    assert chapters == [path.stem for path in NOTEBOOKS]
    # besides the pages: Sphinx's own index, module index and search page, nothing else
    others = {str(path.relative_to(book).with_suffix("")) for path in book.rglob("*.html")
              if not path.relative_to(book).parts[0].startswith("_")} - set(built["pages"])
    assert others == {"genindex", "py-modindex", "search"}, others


EXTERNAL_CSS = re.compile(r"""url\(\s*["']?\s*(?:https?:)?//|@import\s+(?:url\()?\s*["']?\s*(?:https?:)?//""", re.I)


def test_no_built_page_names_an_external_url(book):
    """No page names a URL outside the book, not even as a link; no style sheet loads one. (Scripts are judged by
    what they fetch: the browser test fails on any request that leaves 127.0.0.1.)"""
    for path in book.rglob("*.html"):
        text = path.read_text(errors="replace")
        outside = re.search(r"https?://(?!127\.0\.0\.1[:/])", text)
        assert not outside, (path.relative_to(book), text[max(0, outside.start() - 80):outside.end() + 80])
    for path in book.glob("_static/**/*.css"):
        match = EXTERNAL_CSS.search(path.read_text(errors="replace"))
        assert not match, (path.relative_to(book), match.group(0))


def test_executed_chapters_have_outputs_and_no_traceback(book):
    built = json.loads((book / "build.json").read_text())
    for page in built["pages"]:
        if not page.startswith("notebooks/"):
            continue
        text = (book / f"{page}.html").read_text()
        assert "Traceback (most recent call last)" not in text, page
        if f"{page}.ipynb" in built["not_executed"]:
            assert "This build did not execute" in text, page
        else:
            assert 'class="cell_output' in text and "This chapter is the notebook" in text, page
            assert f"../_sources/{page}.ipynb" in text, page
            assert (book / "_sources" / f"{page}.ipynb").is_file(), page
            assert "also a chapter of the tutorial's book" not in text, page     # the note says it instead
            cells = re.findall(r"<td[^>]*>(.*?)</td>", text, re.S)
            assert not [cell for cell in cells if re.search(r"\d %| ± ", cell)], page  # "68.2 %" stays on a line
        cells = json.loads((ROOT / f"{page}.ipynb").read_text())["cells"]
        solutions = sum("solution" in cell.get("metadata", {}).get("tags", []) for cell in cells)
        assert text.count("tag_hide-input") == solutions, f"{page}: the solution cells are folded away"


def test_a_second_build_executes_nothing(book):
    """The same build again: every notebook comes from the cache, and the book is the same."""
    built = json.loads((book / "build.json").read_text())
    executes = [page.split("/")[1][:2] for page in built["pages"] if page.startswith("notebooks/")
                and f"{page}.ipynb" not in built["not_executed"]]
    again = book_build.build(book.parent, fast=built["mode"] == "fast",
                             execute=executes if built["not_executed"] else None, quiet=True)
    rebuilt = json.loads((again / "build.json").read_text())
    assert again == book and rebuilt["executed"] == [] and rebuilt["pages"] == built["pages"], rebuilt


def test_the_cache_key_follows_the_inputs_not_the_prose(tmp_path):
    for name, text in {"tactile_tutorial/pads.py": "K = 1", "sweeps/noise.toml": "seeds = [0]",
                       "assets/results.json": "{}", "environment.txt": "numpy==2", "README.md": "# hi",
                       "docs/why.md": "why", "tests/test_x.py": "", "notebooks/00_x.ipynb": "{}"}.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    names = {str(path.relative_to(tmp_path)) for path in book_build.input_files(tmp_path)}
    assert names == {"tactile_tutorial/pads.py", "sweeps/noise.toml", "assets/results.json", "environment.txt"}
    before = book_build.inputs_digest(tmp_path / "notebooks", root=tmp_path)
    (tmp_path / "README.md").write_text("# prose changed")
    assert book_build.inputs_digest(tmp_path / "notebooks", root=tmp_path) == before
    (tmp_path / "sweeps/noise.toml").write_text("seeds = [1]")
    assert book_build.inputs_digest(tmp_path / "notebooks", root=tmp_path) != before


class _Ids(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids = set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("id", "name") and value:
                self.ids.add(value)


@functools.lru_cache(maxsize=None)
def _ids(path: Path) -> frozenset:
    parser = _Ids()
    parser.feed(path.read_text(errors="replace"))
    return frozenset(parser.ids)


def _chromium() -> str | None:
    named = os.environ.get("TACTILE_TUTORIAL_CHROMIUM")
    if named:
        return named
    return next(filter(None, map(shutil.which, ("chromium", "chromium-browser", "google-chrome"))), None)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def served(book):
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(book)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


MATH_DONE = r"""() => new Promise(done => {
  const containers = () => document.querySelectorAll('span.math.notranslate, div.math.notranslate');
  if (!containers().length) { done({math: 0, rendered: 0, errors: 0, raw: 0}); return; }
  const count = () => ({math: containers().length,
                        rendered: [...containers()].filter(e => e.querySelector('mjx-container svg')).length,
                        errors: document.querySelectorAll('mjx-merror, [data-mjx-error]').length,
                        raw: [...containers()].filter(e => /\\\(|\\\[/.test(e.innerText)).length});
  const deadline = Date.now() + 30000;
  const wait = () => window.MathJax && MathJax.startup && MathJax.startup.promise
    ? MathJax.startup.promise.then(() => done(count()))
    : Date.now() > deadline ? done({...count(), loaded: false}) : setTimeout(wait, 100);
  wait();
})"""

STRAY_TEX = r"""() => {
  const article = document.querySelector('article') || document.body;
  const copy = article.cloneNode(true);
  copy.querySelectorAll('pre, code, script, style, mjx-container, .cell_input').forEach(e => e.remove());
  return (copy.textContent.match(/\$[^$\n]{0,300}?\\[a-zA-Z]+|\\\(|\\\[/g) || []).slice(0, 3);
}"""
"""TeX the reader would see as text: a dollar sign before a backslash command outside rendered math, or a raw
opening delimiter of inline or display math."""

IMAGES = """() => Promise.all([...document.querySelectorAll('article img, main img')].map(async img => {
  try { await img.decode(); } catch (e) { return {src: img.src.slice(0, 80), ok: false}; }
  return {src: img.src.slice(0, 80), ok: img.naturalWidth > 0 && img.naturalHeight > 0};
}))"""

FEATURE = """([heading, tag]) => {
  const h = [...document.querySelectorAll('h2, h3')].find(e => e.textContent.trim().startsWith(heading));
  if (!h) return null;
  const all = [...document.querySelectorAll(tag)];
  const next = all.find(e => h.compareDocumentPosition(e) & Node.DOCUMENT_POSITION_FOLLOWING);
  if (!next) return null;
  next.setAttribute('data-featured', '1');
  const box = next.getBoundingClientRect();
  return {width: box.width, height: box.height};
}"""

VIDEOS = """() => Promise.all([...document.querySelectorAll('video')].map(video => new Promise(done => {
  const source = video.currentSrc || video.src || (video.querySelector('source') || {}).src || '';
  const type = (video.querySelector('source') || {}).type || (source.match(/^data:([^;,]+)/) || [])[1] || '';
  const report = () => done({source: source.slice(0, 40), type, playable: video.canPlayType(type),
                             ready: video.readyState, duration: video.duration, width: video.videoWidth});
  if (video.readyState >= 1) { report(); return; }
  video.addEventListener('loadedmetadata', report, {once: true});
  video.addEventListener('error', report, {once: true});
  video.preload = 'metadata'; video.load();
  setTimeout(report, 20000);
})))"""


def test_every_page_in_a_real_browser(book, served):
    chromium = _chromium()
    if chromium is None:
        if os.environ.get("TACTILE_TUTORIAL_REQUIRE_BROWSER") == "1":
            pytest.fail("no Chromium found (chromium, chromium-browser, google-chrome or TACTILE_TUTORIAL_CHROMIUM)")
        pytest.skip("no Chromium on this machine (apt-get install chromium); CI installs one")
    sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright
    shots = Path(os.environ.get("TACTILE_TUTORIAL_BOOK_SCREENSHOTS", book.parent / "screenshots"))
    shots.mkdir(parents=True, exist_ok=True)
    built = json.loads((book / "build.json").read_text())
    executed = [page for page in built["pages"] if f"{page}.ipynb" not in built["not_executed"]]
    problems, seen = [], {"images": 0, "videos": 0, "math": 0}
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=[
            "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
            "--disable-component-update", "--disable-sync"])
        context = browser.new_context(viewport={"width": 1400, "height": 1000})
        for page_name in built["pages"]:
            page = context.new_page()
            errors, outside, failed = [], [], []
            page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
            page.on("pageerror", lambda error: errors.append(str(error)))
            page.on("request", lambda request: outside.append(request.url)
                    if not request.url.startswith((served, "data:", "blob:", "about:")) else None)
            page.on("requestfailed", lambda request: failed.append(request.url))
            page.on("response", lambda response: failed.append(f"{response.status} {response.url}")
                    if response.status >= 400 else None)
            page.goto(f"{served}/{page_name}.html", wait_until="load")
            math = page.evaluate(MATH_DONE)
            stray = page.evaluate(STRAY_TEX)
            images = page.evaluate(IMAGES)
            videos = page.evaluate(VIDEOS)
            links = page.evaluate("[...document.querySelectorAll('a[href]')].map(a => a.href)")
            page.screenshot(path=str(shots / f"{page_name.replace('/', '__')}.png"))
            if page_name in FEATURED and page_name in executed:
                box = page.evaluate(FEATURE, list(FEATURED[page_name]))
                if not box or not box["width"] or not box["height"]:
                    problems.append(f"{page_name}: no visible {FEATURED[page_name][1]} after {FEATURED[page_name][0]!r}")
                else:
                    featured = page.locator("[data-featured]")
                    featured.scroll_into_view_if_needed()
                    page.evaluate("window.scrollBy(0, -120)")
                    page.wait_for_timeout(300)
                    page.screenshot(path=str(shots / f"featured__{page_name.replace('/', '__')}.png"))
            where = f"{page_name}:"
            problems += [f"{where} console error {text!r}" for text in errors]
            problems += [f"{where} fetched from outside 127.0.0.1: {url}" for url in outside]
            problems += [f"{where} request failed: {url}" for url in failed]
            problems += [f"{where} image not decoded: {image['src']}" for image in images if not image["ok"]]
            problems += [f"{where} video not playable: {video}" for video in videos
                         if not (video["source"] and video["playable"] and video["ready"] >= 1
                                 and video["duration"] > 0 and video["width"] > 0)]
            if math["math"]:
                if math["rendered"] < math["math"] or math["errors"] or math["raw"] or math.get("loaded") is False:
                    problems.append(f"{where} math not rendered: {math}")
            problems += [f"{where} TeX shown as text: {text!r}" for text in stray]
            for href in links:
                parts = urlsplit(href)
                if parts.scheme in ("http", "https") and not href.startswith(served):
                    problems.append(f"{where} external link {href}")
                    continue
                if not href.startswith(served):
                    continue
                target = book / unquote(parts.path).lstrip("/")
                if target.is_dir():
                    target = target / "index.html"
                if not target.is_file():
                    problems.append(f"{where} broken link {href}")
                elif parts.fragment and target.suffix == ".html" and unquote(parts.fragment) not in _ids(target):
                    problems.append(f"{where} link to a missing anchor {href}")
            if page_name in executed and page_name.startswith("notebooks/"):
                seen["images"] += len(images)
                seen["videos"] += len(videos)
            seen["math"] += math["math"]
            page.close()

        # the search box finds a word of notebook 05
        page = context.new_page()
        page.goto(f"{served}/index.html")
        page.locator("button.search-button__button:visible").first.click()     # the theme's search box opens
        page.locator("input[name='q']:visible").first.fill(SEARCH_WORD)
        page.keyboard.press("Enter")
        page.wait_for_selector("#search-results ul.search li a", timeout=30000)
        page.wait_for_timeout(500)
        hits = page.evaluate("[...document.querySelectorAll('#search-results ul.search li a')].map(a => a.href)")
        page.screenshot(path=str(shots / "search.png"))
        assert any("notebooks/05_hand_and_objects.html" in hit for hit in hits), hits
        browser.close()
    assert not problems, "\n".join(problems[:50])
    assert seen["images"] >= 10 and seen["videos"] >= 2 and seen["math"] >= 20, (
        f"fewer outputs than the suite's book (executing {SUITE_EXECUTES}) or the whole book has: {seen}")
