"""What a reader meets, checked in a real browser (headless Chromium, tests/browser.py):
the built documentation and a finished run's report (``results/report.html`` of ``make``).
The report's heading and first figure are inside the first window at 1400x1000 and
1920x1400; no page has text wider than its content box; no page shows a raw template
(``{{``), an unrendered role (``:func:``), an eaten ``results/<name>/`` (``results/ /``)
or an option typeset with an en dash; every image loads; nothing is fetched from the
network. Without a browser the checks fail, saying how to install one."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from browser import Browser, executable  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SIZES = [(1400, 1000), (1920, 1400)]

pytestmark = pytest.mark.slow

# The reader-facing problems a page's text or layout can show, as one JavaScript function
# run in the page: {raw: [...], overflow: [...], images: [...], network: [...]}.
PAGE_CHECKS = r"""
(() => {
  const text = document.body.innerText;
  const raw = [];
  const patterns = [["raw template", /\{\{\s*\w|\{%/],
                    ["unrendered role", /:(func|mod|data|class|meth):`/],
                    ["eaten <...>", /results\/ \//],
                    ["option with an en dash", /(^|\s)\u2013[a-z]{2}/m],
                    ["how the project was built", /\bissue \d+|\bCommand [12]\b|\bthis session\b/]];
  for (const [what, re] of patterns) {
    const m = text.match(re);
    if (m) raw.push(what + ": ..." + text.slice(Math.max(0, m.index - 40), m.index + 40) + "...");
  }
  const box = document.querySelector(".bd-article") || document.body;
  const right = box.getBoundingClientRect().right + 1;
  const overflow = [];
  for (const el of box.querySelectorAll("p, li, td, th, dt, dd, pre, h1, h2, h3, h4, table, img")) {
    const r = el.getBoundingClientRect();
    if (r.width === 0) continue;
    const scroller = el.closest(".bd-toc, .table-wrapper, .pst-scrollable-table-container");
    if (r.right > right && !scroller)
      overflow.push(el.tagName + ": " + (el.innerText || el.src || "").slice(0, 60));
    if (el.tagName === "PRE" && el.scrollWidth > el.clientWidth + 1)
      overflow.push("PRE scrolls: " + el.innerText.slice(0, 60));
  }
  const images = Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))
                      .map(i => i.src.slice(0, 80));
  const network = performance.getEntriesByType("resource").map(e => e.name)
                             .filter(n => /^https?:/.test(n));
  return {raw, overflow: overflow.slice(0, 10), images, network};
})()
"""


@pytest.fixture(scope="module")
def browser():
    if executable() is None:
        pytest.fail("no Chromium on PATH: the browser checks cannot run (Debian: apt-get install -y "
                    "chromium)", pytrace=False)
    with Browser(*SIZES[0]) as b:
        yield b


@pytest.fixture(scope="module")
def docs_html(tmp_path_factory):
    """make docs in a copy of the tree, as tests/test_docs.py builds it."""
    tmp = tmp_path_factory.mktemp("docs")
    for name in ("docs", "workflow", "notebooks", "config", "src"):
        shutil.copytree(ROOT / name, tmp / name,
                        ignore=shutil.ignore_patterns("_build", "_generated", "__pycache__", "*.egg-info"))
    shutil.copy(ROOT / "config.yaml", tmp / "config.yaml")
    p = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q",
                        "docs", "docs/_build/html"], cwd=tmp, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-3000:]
    return tmp / "docs" / "_build" / "html"


@pytest.fixture(scope="module")
def report_html():
    """``results/report.html`` of this tree, or the report GYROAKF_REPORT names (a run of
    another clone: only read)."""
    path = Path(os.environ.get("GYROAKF_REPORT") or ROOT / "results" / "report.html")
    if not path.exists():
        pytest.fail(f"no finished run's report ({path}): run `make` first", pytrace=False)
    return path


def check_page(b: Browser, url: str) -> list[str]:
    b.open(url)
    found = b.eval(PAGE_CHECKS)
    return [f"{url}: {kind}: {x}" for kind, items in found.items() for x in items]


def test_every_docs_page_reads_cleanly(browser, docs_html):
    pages = sorted(p for p in docs_html.rglob("*.html")
                   if not {"_modules", "_sources", "_static"} & set(p.relative_to(docs_html).parts)
                   and p.name not in ("genindex.html", "search.html", "py-modindex.html"))
    assert len(pages) > 20
    problems = [x for p in pages for x in check_page(browser, p.as_uri())]
    assert not problems, "\n".join(problems)


def test_the_landing_page_has_a_figure_an_example_and_the_paper(browser, docs_html):
    browser.open((docs_html / "index.html").as_uri())
    assert browser.eval("document.querySelectorAll('.bd-article img').length") >= 1
    assert "import gyroakf" in browser.eval("document.body.innerText") or \
        "from gyroakf" in browser.eval("document.body.innerText")
    assert browser.eval("!!document.querySelector('a[href=\"https://doi.org/10.3390/s18113943\"]')")


def test_the_math_renders_offline(browser, docs_html):
    browser.open((docs_html / "method.html").as_uri(), settle_s=2.0)
    assert browser.eval("document.querySelectorAll('mjx-container').length") > 0


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_the_report_opens_on_its_heading_and_first_figure(browser, report_html, size):
    browser.resize(*size)
    try:
        browser.open(report_html.as_uri(), settle_s=2.0)
        boxes = browser.eval("""(() => {
          const r = e => e && e.getBoundingClientRect().toJSON();
          const img = document.querySelector('#app .prose img');
          return {h1: r(document.querySelector('#app .prose h1')), img: r(img),
                  loaded: !!img && img.complete && img.naturalWidth > 0}; })()""")
        w, h = size
        assert boxes["h1"] and 0 <= boxes["h1"]["top"] and boxes["h1"]["bottom"] <= h, boxes
        assert boxes["img"] and boxes["loaded"], boxes
        assert 0 <= boxes["img"]["top"] and boxes["img"]["bottom"] <= h and boxes["img"]["right"] <= w, boxes
        problems = [x for x in browser.eval(PAGE_CHECKS)["raw"]]
        assert not problems, problems
        assert not browser.eval(PAGE_CHECKS)["images"]
    finally:
        browser.resize(*SIZES[0])
