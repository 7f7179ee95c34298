"""The manual builds with ``mkdocs build --strict``; every page opens in Chromium with its images.

The site is built once into a temporary folder. Headless Chromium then opens every built
page at once, each in an iframe of one check page (``--allow-file-access-from-files`` lets it
read their documents), and reports each page's heading and whether each image loaded. The
browser tests are skipped without Chromium (``.ci/run`` installs Debian's ``chromium``).
"""

from __future__ import annotations

import html.parser
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from baxter_imitate.envs import LATEST_IDS

from baxter_imitate.evaluation import report

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = report.find_chromium()
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH (apt-get install chromium; .ci/run installs it)"
)
# the manual's hand-written pages (docs/*.md) and the generated ones every build must have
PAGES = ("index", "getting-started", "world", "dataset", "learning", "recipes", "baselines",
         "evaluation", "benchmarks", "results", "envs/index")  # fmt: skip
QUIET = {"NO_MKDOCS_2_WARNING": "1", "DISABLE_MKDOCS_2_WARNING": "true"}  # plugins' banners


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    build = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file",
         str(ROOT / "mkdocs.yml"), "--site-dir", str(out)],
        capture_output=True, text=True, timeout=600, env={**os.environ, **QUIET},
    )  # fmt: skip
    log = build.stdout + build.stderr
    assert build.returncode == 0, f"mkdocs build --strict failed:\n{log[-6000:]}"
    assert not re.findall(r"^WARNING.*$", log, re.M), log[-6000:]
    return out


# ---------------------------------------------------------------------------- the build
def test_every_section_and_every_task_has_its_page(site):
    for page in PAGES:
        assert (site / f"{page}.html").exists(), f"docs/{page}.md was not built"
    for task, env_id in LATEST_IDS.items():
        page = (site / "envs" / f"{task}.html").read_text()
        assert env_id in page and "Version History" in page, f"envs/{task}.html"
    recipes = (site / "recipes.html").read_text()
    assert "hierarchy-pour" in recipes and "pour64_noise6.h5" in recipes
    # task transfer's recipes and the held-out tasks' files are on the page too
    assert "inverse-model-transfer" in recipes and "push_two_hands64.h5" in recipes


def test_the_api_reference_has_every_module(site):
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import hooks
    finally:
        sys.path.remove(str(ROOT / "docs"))
    mirror = hooks.write_mirror()
    reference = "".join(p.read_text() for p in (site / "reference").glob("*.html"))
    for path in (mirror / "baxter_imitate").rglob("*.py"):
        parts = path.relative_to(mirror).with_suffix("").parts
        if "assets" in parts:
            continue
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        assert f'id="{name}"' in reference, f"{name} is missing from the API reference"


def test_the_readme_regions_reach_the_manual(site):
    assert "StartPose" in (site / "evaluation.html").read_text()  # the plug-in example
    readme = (ROOT / "README.md").read_text()
    block = readme.split("<!-- comparison:start", 1)[1].split("<!-- comparison:end -->")[0]
    results = (site / "results.html").read_text()
    words = re.findall(r"[A-Za-z]{6,}", block.split("\n", 1)[1])[:12]
    assert words and all(w in results for w in words), "results.md lost the README's table"


class _Loads(html.parser.HTMLParser):
    """Every URL a page loads by itself (not the links a reader may follow)."""

    ATTRS = {"script": "src", "img": "src", "iframe": "src", "source": "src", "video": "src",
             "audio": "src", "embed": "src", "link": "href"}  # fmt: skip
    FETCHED = {"stylesheet", "preload", "modulepreload", "icon", "preconnect", "manifest"}

    def __init__(self):
        super().__init__()
        self.urls = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "link" and not self.FETCHED & set((attrs.get("rel") or "").split()):
            return
        url = attrs.get(self.ATTRS.get(tag, ""))
        if url:
            self.urls.append(url)


def test_no_page_fetches_anything_from_the_network(site):
    remote = re.compile(r"^(https?:)?//")
    for page in site.rglob("*.html"):
        parser = _Loads()
        parser.feed(page.read_text())
        fetched = [u for u in parser.urls if remote.match(u)]
        assert not fetched, f"{page.relative_to(site)} loads {fetched}"
    for css in site.rglob("*.css"):
        assert not re.search(r"(@import|url\()\s*['\"]?(https?:)?//", css.read_text()), css


# ---------------------------------------------------------------------------- the browser
_CHECK = """<!DOCTYPE html><html><body><pre id="docs-check"></pre><script>
const pages = %s, results = {};
let left = pages.length;
for (const page of pages) {
  const frame = document.createElement("iframe");
  frame.onload = () => {
    try {
      const d = frame.contentDocument, h1 = d.querySelector("h1");
      results[page] = {h1: h1 ? h1.textContent : null, images: [...d.images].map(
        i => [i.getAttribute("src"), i.complete && i.naturalWidth > 0])};
    } catch (err) { results[page] = {error: String(err)}; }
    if (--left === 0) document.getElementById("docs-check").textContent = JSON.stringify(results);
  };
  frame.src = page;
  document.body.appendChild(frame);
}
</script></body></html>
"""


def open_pages(folder: Path, pages: list[str]) -> dict:
    """Open ``pages`` (paths under ``folder``) in headless Chromium; each one's h1 and images.

    Returns ``{page: {"h1": text or None, "images": [[src, loaded], ...]}}`` (or
    ``{"error": ...}`` for a page whose document could not be read).
    """
    check = folder / "_docs_check.html"
    check.write_text(_CHECK % json.dumps(pages))
    with tempfile.TemporaryDirectory(prefix="baxter-docs-") as profile:
        run = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--mute-audio",
             "--allow-file-access-from-files", f"--user-data-dir={profile}",
             "--virtual-time-budget=30000", "--dump-dom", check.resolve().as_uri()],
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
    check.unlink()
    assert run.returncode == 0, run.stderr[-2000:]
    found = re.search(r'<pre id="docs-check">(.*?)</pre>', run.stdout, re.S)
    assert found and found.group(1), f"Chromium did not finish loading the pages: {pages}"
    return json.loads(html.unescape(found.group(1)))


@needs_chromium
def test_every_page_opens_with_its_images(site):
    pages = sorted(p.relative_to(site).as_posix() for p in site.rglob("*.html"))
    results = open_pages(site, pages)
    assert sorted(results) == pages
    for page, result in results.items():
        assert "error" not in result, f"{page}: {result['error']}"
        assert result["h1"], f"{page} has no heading"
        for src, loaded in result["images"]:
            assert (site / page).parent.joinpath(src).resolve().is_file(), f"{page}: {src}"
            assert loaded, f"{page}: the image {src} did not load"
    front = results["index.html"]["images"]
    assert ["images/front.png", True] in front
    for task in LATEST_IDS:  # a task with a committed picture shows it
        if (ROOT / "docs" / "images" / "envs" / f"{task}.png").exists():
            assert [f"../images/envs/{task}.png", True] in results[f"envs/{task}.html"]["images"]


@needs_chromium
def test_the_browser_check_catches_a_missing_image(tmp_path):
    good = ROOT / "docs" / "images" / "front.png"
    (tmp_path / "front.png").write_bytes(good.read_bytes())
    (tmp_path / "good.html").write_text('<h1>Good</h1><img src="front.png">')
    (tmp_path / "bad.html").write_text('<h1>Bad</h1><img src="missing.png">')
    results = open_pages(tmp_path, ["good.html", "bad.html"])
    assert results["good.html"]["images"] == [["front.png", True]]
    assert results["bad.html"]["images"] == [["missing.png", False]]
