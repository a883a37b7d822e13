"""The built documentation as a browser sees it: served over HTTP, rendered by headless
Chromium, and its rendered DOM checked for math that did not typeset and links that lead
nowhere.

``serve(folder)`` serves a built site on 127.0.0.1 (a free port, a thread) and records every
request it could not answer; ``dump_doms`` renders pages with Chromium (``--dump-dom`` after
MathJax has run); ``parse`` reads a rendered page; ``math_problems`` and ``link_problems``
say, in one line each, what is wrong. ``measure_math`` renders a page served with
``serve(folder, inject=MEASURE)`` and returns how its typeset math is laid out (sizes,
scrolling, fonts), as the browser computed it.
"""

from __future__ import annotations

import contextlib
import functools
import html
import http.server
import io
import json
import os
import re
import subprocess
import tempfile
import threading
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path, PurePosixPath
from urllib.parse import unquote, urlsplit

# the text of an element inside these is not prose (code, scripts, MathJax's own sources)
_RAW_TAGS = {"script", "style", "pre", "code", "textarea", "kbd", "samp"}
# TeX that MathJax should have turned into math: display and inline delimiters, environments,
# and a $...$ that holds a TeX command
_UNRENDERED = re.compile(r"\$\$|\\\[|\\\(|\\begin\{|\$[^$\s][^$]*\\[A-Za-z]+[^$]*\$")
# what MathJax 2 (CommonHTML, HTML-CSS) and 3 put in a typeset formula
_TYPESET = re.compile(r"\b(MathJax|MathJax_CHTML|mjx-chtml|MathJax_Display)\b")
_ERROR_CLASSES = re.compile(r"\b(mjx-merror|MathJax_Error|merror|noError)\b")
_VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
         "track", "wbr"}


@dataclass
class MathElement:
    """A ``div.math`` or ``span.math`` Sphinx emitted, and whether MathJax typeset it."""

    tag: str
    source: str = ""
    typeset: bool = False


@dataclass
class Page:
    """What the checks need of a rendered page."""

    ids: set[str] = field(default_factory=set)
    links: list[tuple[str, str, str]] = field(default_factory=list)  # (tag, attribute, url)
    math: list[MathElement] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)  # MathJax error elements and messages
    raw_tex: list[str] = field(default_factory=list)  # prose that still holds TeX


class _Reader(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.page = Page()
        self.stack: list[tuple[str, MathElement | None, bool]] = []  # tag, math, raw

    def _raw(self) -> bool:
        return any(raw for _, _, raw in self.stack)

    def _math(self) -> MathElement | None:
        return next((m for _, m, _ in reversed(self.stack) if m is not None), None)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = {k: v or "" for k, v in attrs}
        classes = values.get("class", "")
        if "id" in values:
            self.page.ids.add(values["id"])
        if tag == "a" and "name" in values:
            self.page.ids.add(values["name"])
        for attribute in ("href", "src"):
            if attribute in values and tag in ("a", "img", "link", "script", "iframe",
                                               "source"):
                self.page.links.append((tag, attribute, values[attribute]))
        if tag == "merror" or _ERROR_CLASSES.search(classes):
            self.page.errors.append(f"<{tag} class={classes!r}>")
        enclosing = self._math()
        if enclosing is not None and (_TYPESET.search(classes) or tag.startswith("mjx-")):
            enclosing.typeset = True
        math = None
        if tag in ("div", "span") and re.search(r"(^|\s)math(\s|$)", classes):
            math = MathElement(tag)
            self.page.math.append(math)
        if tag not in _VOID:
            raw = tag in _RAW_TAGS or "MathJax_Preview" in classes
            self.stack.append((tag, math, raw))

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.handle_starttag(tag, attrs)
        if tag not in _VOID:
            self.handle_endtag(tag)

    def handle_endtag(self, tag: str) -> None:
        for i in range(len(self.stack) - 1, -1, -1):
            if self.stack[i][0] == tag:
                del self.stack[i:]
                return

    def handle_data(self, data: str) -> None:
        math = self._math()
        if math is not None:
            math.source += data
        if "Math Processing Error" in data:
            self.page.errors.append("Math Processing Error")
        found = None if self._raw() else _UNRENDERED.search(data)
        if found:
            start = max(0, found.start() - 30)
            self.page.raw_tex.append(data[start:found.end() + 30].strip())


def parse(html: str) -> Page:
    """The ids, links, math elements, MathJax errors and leftover TeX of a rendered page."""
    reader = _Reader()
    reader.feed(html)
    reader.close()
    return reader.page


def math_problems(page: Page) -> list[str]:
    """One line per MathJax error, per math element left untypeset, and per piece of prose
    that still holds TeX delimiters."""
    out = [f"MathJax error: {e}" for e in page.errors]
    out += [f"math not typeset: <{m.tag} class=math> {m.source.strip()[:80]!r}"
            for m in page.math if not m.typeset]
    out += [f"TeX left in the text: {text!r}" for text in page.raw_tex]
    return out


def link_problems(site: Path, page_path: str, page: Page, ids_of) -> tuple[list[str], list[str]]:
    """``(problems, external links)`` of a page at ``page_path`` (relative to ``site``):
    every local href/src must name a file of the built site, and its #fragment an id of that
    page (``ids_of(path)`` gives a page's ids). External http(s) links are listed, not
    fetched."""
    problems, external = [], []
    here = PurePosixPath(page_path).parent
    for tag, attribute, url in page.links:
        parts = urlsplit(url)
        if parts.scheme in ("http", "https") or url.startswith("//"):
            external.append(url)
            continue
        if parts.scheme in ("mailto", "javascript", "data", "tel"):
            continue
        if parts.scheme:
            problems.append(f"<{tag} {attribute}={url!r}>: unexpected scheme")
            continue
        path = unquote(parts.path)
        if not path:
            target = PurePosixPath(page_path)
        else:
            target = PurePosixPath(*_normalise(here / path).parts)
        file = site / target
        if file.is_dir():
            target, file = target / "index.html", file / "index.html"
        if not file.is_file():
            problems.append(f"<{tag} {attribute}={url!r}>: no file {target}")
            continue
        fragment = unquote(parts.fragment)
        if fragment and target.suffix == ".html" and fragment not in ids_of(str(target)):
            problems.append(f"<{tag} {attribute}={url!r}>: no id {fragment!r} in {target}")
    return problems, external


def _normalise(path: PurePosixPath) -> PurePosixPath:
    parts: list[str] = []
    for part in path.parts:
        if part == "..":
            if parts:
                parts.pop()
        elif part not in (".", ""):
            parts.append(part)
    return PurePosixPath(*parts) if parts else PurePosixPath(".")


class _Handler(http.server.SimpleHTTPRequestHandler):
    missing: list[str]
    inject: str | None = None

    def send_head(self):
        """A page with ``inject`` before its ``</body>``; any other file as it is."""
        path = self.translate_path(self.path)
        if os.path.isdir(path):
            path = os.path.join(path, "index.html")
        if self.inject is None or not path.endswith(".html") or not os.path.isfile(path):
            return super().send_head()
        body = Path(path).read_bytes().replace(b"</body>", self.inject.encode() + b"</body>", 1)
        self.send_response(200)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        return io.BytesIO(body)

    def log_message(self, format: str, *args) -> None:  # noqa: A002 - the base's name
        pass

    def send_error(self, code: int, message: str | None = None, explain: str | None = None
                   ) -> None:
        if code == 404 and not self.path.startswith("/favicon.ico"):
            self.missing.append(self.path)
        super().send_error(code, message, explain)


@contextlib.contextmanager
def serve(folder: Path, inject: str | None = None) -> Iterator[tuple[str, list[str]]]:
    """``(base URL, missing)``: ``folder`` served on 127.0.0.1 at a free port until the block
    ends; ``missing`` collects every path requested that is not there (but favicon.ico).
    ``inject``: HTML added to every page before its ``</body>`` (the files stay as built)."""
    missing: list[str] = []
    handler = type("Handler", (_Handler,), {"missing": missing, "inject": inject})
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(handler, directory=str(folder)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/", missing
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync",
                  "--virtual-time-budget=15000")


def dump_dom(chromium: str, url: str, timeout: float = 90, flags: tuple[str, ...] = ()
             ) -> str:
    """The DOM of ``url`` after its scripts ran (15 s of virtual time: MathJax is done), in a
    new browser profile (with Chromium's ``flags`` besides CHROMIUM_FLAGS)."""
    with tempfile.TemporaryDirectory(prefix="symkin-chromium-") as profile:
        result = subprocess.run([chromium, *CHROMIUM_FLAGS, *flags,
                                 f"--user-data-dir={profile}", "--dump-dom", url],
                                capture_output=True, text=True, timeout=timeout)
    if result.returncode != 0 or "<html" not in result.stdout:
        raise RuntimeError(f"chromium could not render {url} (exit {result.returncode}): "
                           f"{result.stderr[-2000:]}")
    return result.stdout


def dump_doms(chromium: str, urls: list[str], workers: int = 2) -> dict[str, str]:
    """``{url: rendered DOM}``, ``workers`` browsers at a time."""
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return dict(zip(urls, pool.map(functools.partial(dump_dom, chromium), urls)))


# Once MathJax (2: its "End" startup hook; 3: its startup promise) has typeset the page, the
# layout of its math as the browser computed it, as JSON in <pre id="symkin-measure">:
# every display formula's width and its scroller's box (the formula's own or the nearest
# around it with overflow-x auto or scroll: scroll and client sizes, edges), the text
# column's edges, and every fraction's font size and its numerator's and
# denominator's, beside the prose's font size.
MEASURE = """<script>
(function () {
  function px(element) { return parseFloat(getComputedStyle(element).fontSize); }
  function measure() {
    var column = document.querySelector("article") || document.body;
    var edges = column.getBoundingClientRect();
    var prose = column.querySelector("p") || column;
    var out = {prose: px(prose), column: [edges.left, edges.right], displays: [],
               fractions: []};
    document.querySelectorAll(".MJXc-display, mjx-container[display=true]").forEach(
      function (formula) {
        var box = formula;  // the formula's scroller: it, or the nearest box around it
        while (box.parentElement && !/auto|scroll/.test(getComputedStyle(box).overflowX))
          box = box.parentElement;
        var r = box.getBoundingClientRect(), s = getComputedStyle(box);
        var math = formula.querySelector(".mjx-math, mjx-math");
        out.displays.push({scroller: box.tagName.toLowerCase() + "." + box.className,
          scrollWidth: box.scrollWidth, clientWidth: box.clientWidth,
          scrollHeight: box.scrollHeight, clientHeight: box.clientHeight,
          overflowX: s.overflowX, left: r.left, right: r.right,
          content: math ? math.getBoundingClientRect().width : 0,
          tex: (formula.parentNode.querySelector("script") || {}).textContent || ""});
      });
    document.querySelectorAll(".mjx-mfrac, mjx-mfrac").forEach(function (frac) {
      var num = frac.querySelector(".mjx-numerator, mjx-num");
      var den = frac.querySelector(".mjx-denominator, mjx-den");
      if (!num || !den) return;
      out.fractions.push({size: px(frac), numerator: px(num), denominator: px(den),
                          height: frac.getBoundingClientRect().height});
    });
    var pre = document.createElement("pre");
    pre.id = "symkin-measure";
    pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }
  window.addEventListener("load", function () {
    if (window.MathJax && MathJax.Hub) MathJax.Hub.Register.StartupHook("End", measure);
    else if (window.MathJax && MathJax.startup) MathJax.startup.promise.then(measure);
    else measure();
  });
})();
</script>"""

MEASURE_WINDOW = ("--window-size=1280,1024",)  # a desktop browser's: the sidebars shown


def measure_math(chromium: str, url: str) -> dict:
    """How the typeset math of ``url`` (served with ``inject=MEASURE``) is laid out in a
    1280 x 1024 window: ``{"prose": px, "column": [left, right], "displays": [...],
    "fractions": [...]}`` (see MEASURE)."""
    dom = dump_dom(chromium, url, flags=MEASURE_WINDOW)
    found = re.search(r'<pre id="symkin-measure">(.*?)</pre>', dom, re.S)
    if found is None:
        raise RuntimeError(f"{url}: the measuring script did not report (MathJax never "
                           "finished?)")
    return json.loads(html.unescape(found.group(1)))
