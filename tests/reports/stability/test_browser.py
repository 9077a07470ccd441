"""The report as a reader sees it in Chromium at 1400 x 900: the overall verdict and its badge
on the first screen, every formula typeset (no raw LaTeX, no ``**``), every image decoded,
every internal link resolved.

One quick default report (with ``--pdf``, so its PDF is checked too) is read, the one
``default_report`` (``tests/conftest.py``) builds once per test process; a
checking script is injected into a copy of its ``report.html``, headless Chromium loads the
copy (:func:`fuzzytrack.reports.browser.dump_dom`) and the script's findings are read back
from the DOM as JSON.  Skipped where Chromium is not installed.
"""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import pytest
from fuzzytrack.controller.outfiles import MANIFEST
from fuzzytrack.reports import browser

pytestmark = [
    pytest.mark.skipif(
        browser.find_chromium() is None,
        reason="Chromium is not installed (chromium, chromium-browser or google-chrome on "
        "PATH; Debian package 'chromium')",
    ),
    pytest.mark.xdist_group("default-report"),  # shares default_report with test_cmd_report
]

#: The window the reader opens the report in [CSS px]; the first screen is its first HEIGHT px.
WIDTH, HEIGHT = 1400, 900

#: Run after the page has loaded (images decoded, MathML laid out); writes its findings,
#: base64-encoded JSON, into ``<div id="fuzzytrack-check">``.
CHECK_SCRIPT = """<script>
window.addEventListener('load', function () { requestAnimationFrame(function () {
  function box(e) {
    var b = e.getBoundingClientRect();
    return {top: b.top, bottom: b.bottom, left: b.left, right: b.right,
            width: b.width, height: b.height};
  }
  var overall = document.querySelector("[data-verdict='overall']");
  var badge = overall ? overall.querySelector('.badge') : null;
  var math = Array.from(document.querySelectorAll('math')).map(function (m) {
    return {box: box(m), merror: m.querySelectorAll('merror').length,
            text: m.textContent.slice(0, 80)};
  });
  var raw = [];
  var walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT, {
    acceptNode: function (n) {
      var p = n.parentElement;
      if (!p || p.closest('pre, code, script, style')) return NodeFilter.FILTER_REJECT;
      return p.getClientRects().length ? NodeFilter.FILTER_ACCEPT : NodeFilter.FILTER_REJECT;
    }});
  var pattern = /\\\\[a-zA-Z]+|\\$|\\*\\*/g;
  for (var n = walker.nextNode(); n; n = walker.nextNode()) {
    var text = n.nodeValue, m;
    pattern.lastIndex = 0;
    while ((m = pattern.exec(text)) !== null) {
      raw.push({found: m[0], context: text.slice(Math.max(0, m.index - 40), m.index + 40)});
    }
  }
  var images = Array.from(document.images).map(function (i) {
    return {ok: i.complete && i.naturalWidth > 0, alt: i.alt.slice(0, 80)};
  });
  var broken = Array.from(document.querySelectorAll('a[href^="#"]')).map(function (a) {
    return decodeURIComponent(a.getAttribute('href').slice(1));
  }).filter(function (id) { return !document.getElementById(id); });
  var out = {viewport: {width: innerWidth, height: innerHeight}, scrollY: scrollY,
             overall: overall ? box(overall) : null, badge: badge ? box(badge) : null,
             math: math, raw: raw, images: images, broken: broken};
  var div = document.createElement('div');
  div.id = 'fuzzytrack-check';
  div.textContent = btoa(unescape(encodeURIComponent(JSON.stringify(out))));
  document.body.appendChild(div);
}); });
</script>"""


@pytest.fixture(scope="module")
def report(default_report) -> Path:
    """A quick report of the paper's controller, with its PDF (Chromium is installed)."""
    return default_report


@pytest.fixture(scope="module")
def seen(report, tmp_path_factory) -> dict:
    """What the checking script found in a copy of ``report.html`` in Chromium."""
    page = tmp_path_factory.mktemp("page") / "report.html"
    html = (report / "report.html").read_text(encoding="utf-8")
    assert html.count("</body>") == 1
    page.write_text(html.replace("</body>", CHECK_SCRIPT + "</body>"), encoding="utf-8")
    dom = browser.dump_dom(page, window=(WIDTH, HEIGHT), budget_ms=10_000)
    match = re.search(r'<div id="fuzzytrack-check">([A-Za-z0-9+/=]*)</div>', dom)
    assert match, "the checking script did not run (the page did not load)"
    return json.loads(base64.b64decode(match.group(1)).decode("utf-8"))


def test_the_page_is_read_at_1400_by_900(seen):
    # headless Chromium's window of 1400 x 900 has a page 1400 wide and at most 900 high
    assert seen["viewport"]["width"] == WIDTH and 0 < seen["viewport"]["height"] <= HEIGHT
    assert seen["scrollY"] == 0


def _on_first_screen(box: dict, height: float) -> bool:
    """Inside the page's first screen: ``height`` is what the window shows of the page."""
    return (
        box["width"] > 0
        and box["height"] > 0
        and 0 <= box["top"]
        and box["bottom"] <= height
        and 0 <= box["left"]
        and box["right"] <= WIDTH
    )


def test_the_overall_verdict_and_its_badge_are_on_the_first_screen(seen):
    assert seen["overall"] is not None, (
        "the report has no overall verdict ([data-verdict='overall']) before its contents"
    )
    assert seen["badge"] is not None, "the overall verdict has no .badge"
    height = seen["viewport"]["height"]
    assert _on_first_screen(seen["overall"], height), f"overall verdict at {seen['overall']}"
    assert _on_first_screen(seen["badge"], height), f"its badge at {seen['badge']}"


def test_every_formula_is_typeset(seen):
    assert seen["math"], "the report has no <math> element: its formulas are not typeset"
    empty = [m["text"] for m in seen["math"] if m["box"]["width"] <= 0 or m["box"]["height"] <= 0]
    failed = [m["text"] for m in seen["math"] if m["merror"]]
    assert not empty, f"{len(empty)} formulas drawn with no size, e.g. {empty[:3]}"
    assert not failed, f"{len(failed)} formulas with <merror>, e.g. {failed[:3]}"


def test_no_raw_latex_dollar_or_double_star_in_the_visible_text(seen):
    raw = seen["raw"]
    shown = "; ".join(f"{r['found']!r} in {r['context']!r}" for r in raw[:5])
    assert not raw, f"{len(raw)} raw LaTeX, $ or ** outside <pre>/<code>, e.g. {shown}"


def test_every_image_decodes(seen):
    assert seen["images"], "the report has no images"
    broken = [i["alt"] for i in seen["images"] if not i["ok"]]
    assert not broken, f"{len(broken)} of {len(seen['images'])} images do not decode: {broken}"


def test_every_internal_link_resolves(seen):
    assert not seen["broken"], f"links to missing ids: {sorted(set(seen['broken']))}"


def test_the_pdf_is_part_of_the_report(report):
    pdf = report / "report.pdf"
    assert pdf.read_bytes()[:5] == b"%PDF-"
    assert pdf.stat().st_size > 100_000  # the figures are in it
    manifest = json.loads((report / MANIFEST).read_text())
    assert manifest["files"]["report.pdf"] == "report"
