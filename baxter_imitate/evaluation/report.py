"""An HTML report of evaluations and training runs: tables, plots and rollout videos.

:func:`write_report` turns what the harness and the trainer already wrote into one page,
``<out>/report.html``, that opens in a browser from the folder it is in:

* the tables (Markdown pipe tables, as the benchmark scripts print them, become HTML);
* a matplotlib plot of every evaluation's success rates with their Wilson 95% intervals,
  per task (from each ``eval_info.json``'s aggregate);
* a plot of every training run's curves (from each run's ``metrics.csv``);
* the harness's rollout videos (``videos/episode_<i>.mp4``, H.264) in ``<video>`` elements.

Every link is relative, so the folder can be moved or served as it is. The page checks its
own media: a script records each video's duration and each image's size once they load
(in a hidden ``#media-check`` element, JSON) and shows a warning naming any that failed.
:func:`browser_check` loads a report in headless Chromium and returns that record, with a
screenshot: how the tests make sure the page works where people open it.
"""

from __future__ import annotations

import csv
import dataclasses
import html
import json
import math
import os
import shutil
import subprocess
import tempfile
import textwrap
from pathlib import Path

from baxter_imitate.evaluation.runner import FLAGS

ASSETS = "report_files"  # the plots, beside report.html


@dataclasses.dataclass(frozen=True)
class EvalEntry:
    """One evaluation to report: a row label, its task and the harness's output folder."""

    label: str
    task: str
    path: Path


@dataclasses.dataclass(frozen=True)
class RunEntry:
    """One training run to report: a label and the trainer's run folder."""

    label: str
    path: Path


# ---------------------------------------------------------------------------- inputs
def read_metrics(path: str | Path) -> list[dict]:
    """A run's ``metrics.csv`` as rows of floats (empty cells are NaN; no file: ``[]``)."""
    path = Path(path)
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return [
            {k: float(v) if v not in ("", None) else math.nan for k, v in row.items()}
            for row in csv.DictReader(f)
        ]


def read_eval(path: str | Path) -> dict:
    """An evaluation folder's ``eval_info.json``.

    Raises:
        FileNotFoundError: if the folder holds no finished evaluation (the message says
            how to make one).

    """
    info = Path(path) / "eval_info.json"
    if not info.exists():
        raise FileNotFoundError(
            f"no eval_info.json in {path}: run `baxter-imitate eval ... --out {path}` first"
        )
    return json.loads(info.read_text())


# ---------------------------------------------------------------------------- plots
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only: no display on a server
    import matplotlib.pyplot as plt

    return plt


def plot_success(evals: list[tuple[EvalEntry, dict]], path: Path) -> Path:
    """Horizontal bars of each flag's rate per evaluation, Wilson 95% intervals as whiskers.

    One panel per task; the flags are the task's (:data:`~baxter_imitate.evaluation.runner.
    FLAGS`), so pour shows reached / poured / is_success and place reached / dropped.
    """
    plt = _pyplot()
    tasks = [t for t in FLAGS if any(e.task == t for e, _ in evals)]
    heights = [max(1, sum(e.task == t for e, _ in evals)) for t in tasks]
    fig, axes = plt.subplots(
        len(tasks),
        1,
        figsize=(10, 1.2 + 0.75 * sum(heights)),
        squeeze=False,
        gridspec_kw={"height_ratios": heights},
    )
    for ax, task in zip(axes[:, 0], tasks, strict=True):
        rows = [(e, info["aggregate"]) for e, info in evals if e.task == task]
        flags = FLAGS[task]
        bar = 0.8 / len(flags)
        for j, flag in enumerate(flags):
            ys = [i + (j - (len(flags) - 1) / 2) * bar for i in range(len(rows))]
            rates = [agg[flag]["rate"] for _, agg in rows]
            lo = [r - agg[flag]["wilson95"][0] for r, (_, agg) in zip(rates, rows, strict=True)]
            hi = [agg[flag]["wilson95"][1] - r for r, (_, agg) in zip(rates, rows, strict=True)]
            ax.barh(ys, rates, height=bar, xerr=[lo, hi], capsize=2, label=flag)
        ax.set_yticks(range(len(rows)))
        labels = [textwrap.fill(f"{e.label} (n={agg['episodes']})", 34) for e, agg in rows]
        ax.set_yticklabels(labels, fontsize=8)  # wrapped: long labels would squeeze the bars
        ax.invert_yaxis()
        ax.set_xlim(0, 1)
        ax.set_title(f"{task}: rate and Wilson 95% interval", fontsize=10)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))  # off the bars
    axes[-1, 0].set_xlabel("fraction of episodes")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_seed_rates(rows: list[dict], path: Path) -> Path:
    """Each row's rate per training seed as points, beside their mean as a bar.

    A row is ``{"label", "task", "rates"}`` (one rate in [0, 1] per seed); one panel per
    task. A mean over three seeds hides a spread that the points show.
    """
    if not rows:
        raise ValueError(f"no rows to draw in {path}: plot_seed_rates needs one rate list a row")
    plt = _pyplot()
    tasks = list(dict.fromkeys(r["task"] for r in rows))
    fig, axes = plt.subplots(1, len(tasks), figsize=(6 * len(tasks), 0.5 + 0.45 * max(
        sum(r["task"] == t for r in rows) for t in tasks)), squeeze=False)  # fmt: skip
    for ax, task in zip(axes[0], tasks, strict=True):
        mine = [r for r in rows if r["task"] == task]
        for y, row in enumerate(mine):
            rates = [100 * v for v in row["rates"]]
            ax.barh(y, sum(rates) / len(rates), color="#c6dbef", height=0.6)
            ax.scatter(rates, [y] * len(rates), color="#08519c", zorder=3, s=18)
        ax.set_yticks(range(len(mine)), [r["label"] for r in mine], fontsize=8)
        ax.invert_yaxis()
        ax.set_xlim(0, 100)
        ax.set_xlabel("success, % of test episodes (points: seeds; bar: mean)")
        ax.set_title(task)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_training(runs: list[tuple[RunEntry, list[dict]]], path: Path) -> Path:
    """One panel per run: every ``train_*`` and ``val_*`` column of its metrics per epoch."""
    plt = _pyplot()
    cols = min(3, len(runs))
    nrows = math.ceil(len(runs) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3 * nrows), squeeze=False)
    for ax in axes.flat[len(runs) :]:
        ax.set_visible(False)
    for ax, (run, history) in zip(axes.flat, runs, strict=False):
        epochs = [r["epoch"] for r in history]
        keys = [k for k in history[0] if k.startswith(("train_", "val_"))] if history else []
        for key in keys:
            values = [r[key] for r in history]
            ax.plot(
                epochs,
                values,
                marker="o",
                ms=3,
                ls="--" if key.startswith("val_") else "-",
                label=key,
            )
        if keys and all(r[k] > 0 for r in history for k in keys if math.isfinite(r[k])):
            ax.set_yscale("log")  # losses of different sizes on one panel
        ax.set_title(run.label, fontsize=9)
        ax.set_xlabel("epoch")
        if keys:
            ax.legend(fontsize=6)
        else:
            ax.text(0.5, 0.5, "no metrics.csv yet", ha="center", transform=ax.transAxes)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------- HTML
def markdown_table_html(text: str) -> str:
    """A Markdown pipe table (header, ``|---|`` rule, rows) as an HTML ``<table>``.

    Lines that are not table lines become paragraphs, so a table with a note under it
    keeps the note.
    """
    out, rows = [], []

    def flush() -> None:
        if rows:
            head, body = rows[0], [r for r in rows[1:] if not set("".join(r)) <= set("-: ")]
            out.append(
                "<table><thead><tr>"
                + "".join(f"<th>{html.escape(c)}</th>" for c in head)
                + "</tr></thead><tbody>"
                + "".join(
                    "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                    for r in body
                )
                + "</tbody></table>"
            )
            rows.clear()

    for line in text.splitlines():
        if line.strip().startswith("|"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
        else:
            flush()
            if line.strip():
                out.append(f"<p>{html.escape(line.strip())}</p>")
    flush()
    return "\n".join(out)


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; padding: 0 1em; max-width: 1300px;
       color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; }
th { background: #f2f2f2; }
td { white-space: nowrap; }  /* "2/20 [0.03, 0.30]" on one line */
td:first-child, td:nth-child(2) { white-space: normal; }  /* names may wrap */
img.plot { max-width: 100%; border: 1px solid #ddd; }
.videos { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; } figcaption { font-size: 0.8em; max-width: 480px; }
video { width: 480px; max-width: 100%; background: #000; }
.meta td { font-size: 0.85em; } .warning { color: #a00; font-weight: bold; }
"""

# The page checks its own media: each video's metadata and first frame, each image's size.
# The record goes into #media-check as JSON (what browser_check reads); failures are shown.
_SCRIPT = """
(function () {
  const videos = Array.from(document.querySelectorAll("video"));
  const images = Array.from(document.querySelectorAll("img"));
  const record = {videos: {}, images: {}, done: false};
  let pending = videos.length + images.length;
  function finish() {
    record.done = true;
    document.getElementById("media-check").textContent = JSON.stringify(record);
    const bad = Object.entries(record.videos).filter(([, v]) => !(v.duration > 0))
      .concat(Object.entries(record.images).filter(([, v]) => !(v.width > 0)));
    if (bad.length) {
      const box = document.getElementById("media-warning");
      box.hidden = false;
      box.textContent = "This browser could not load: " + bad.map(([k]) => k).join(", ");
    }
  }
  function settle() { pending -= 1; if (pending === 0) finish(); }
  videos.forEach((v) => {
    const key = v.getAttribute("src");
    const note = (error) => {
      if (key in record.videos) return;
      record.videos[key] = {duration: v.duration, width: v.videoWidth, error: error};
      settle();
    };
    v.addEventListener("loadeddata", () => note(null));
    v.addEventListener("error", () => note(v.error ? v.error.code : "error"));
    if (v.readyState >= 2) note(null);
  });
  images.forEach((img) => {
    const key = img.getAttribute("src");
    const note = () => { record.images[key] = {width: img.naturalWidth}; settle(); };
    if (img.complete) note(); else { img.addEventListener("load", note);
                                     img.addEventListener("error", note); }
  });
  if (pending === 0) finish();
})();
"""


def _rel(path: Path, root: Path) -> str:
    return Path(os.path.relpath(Path(path).resolve(), root.resolve())).as_posix()


def write_report(
    out: str | Path,
    title: str,
    tables: list[tuple[str, str, list[str]]] = (),
    evals: list[EvalEntry] = (),
    runs: list[RunEntry] = (),
    missing: list[str] = (),
    meta: dict | None = None,
    figures: list[tuple[str, Path]] = (),
) -> Path:
    """Write ``<out>/report.html`` and its plots (``<out>/report_files/``); returns the page.

    Args:
        out: the folder the page is written in; evaluation and run folders may be anywhere
            (links are relative to ``out``).
        title: the page's heading.
        tables: ``(heading, markdown, notes)`` per table.
        evals: evaluations whose success rates are plotted and whose videos are embedded.
        runs: training runs whose curves are plotted.
        missing: lines naming what could not be run (listed, never given numbers).
        meta: key/value lines shown at the top (versions, profile, timings).
        figures: ``(heading, image)`` pairs shown after the tables (images already written,
            e.g. :func:`plot_seed_rates`'s).

    Raises:
        FileNotFoundError: for an evaluation folder without ``eval_info.json``.

    """
    out = Path(out)
    assets = out / ASSETS
    assets.mkdir(parents=True, exist_ok=True)
    loaded = [(e, read_eval(e.path)) for e in evals]
    parts = [f"<h1>{html.escape(title)}</h1>", '<p id="media-warning" class="warning" hidden></p>']
    if meta:
        parts.append(
            '<table class="meta">'
            + "".join(
                f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(str(v))}</td></tr>"
                for k, v in meta.items()
            )
            + "</table>"
        )
    for heading, markdown, notes in tables:
        parts.append(f"<h2>{html.escape(heading)}</h2>")
        parts.append(markdown_table_html(markdown))
        if notes:
            parts.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>")
    for heading, image in figures:
        parts.append(f"<h2>{html.escape(heading)}</h2>")
        src, alt = _rel(Path(image), out), html.escape(heading)
        parts.append(f'<img class="plot" src="{src}" alt="{alt}">')
    if missing:
        parts.append(
            "<h2>Missing methods</h2><p>Not registered yet, so no numbers:</p><ul>"
            + "".join(f"<li>{html.escape(m)}</li>" for m in missing)
            + "</ul>"
        )
    if loaded:
        plot = plot_success(loaded, assets / "success.png")
        parts.append("<h2>Success rates</h2>")
        parts.append(f'<img class="plot" src="{_rel(plot, out)}" alt="success rates">')
    runs_loaded = [(r, read_metrics(Path(r.path) / "metrics.csv")) for r in runs]
    if runs_loaded:
        plot = plot_training(runs_loaded, assets / "training.png")
        parts.append("<h2>Training curves</h2>")
        parts.append(f'<img class="plot" src="{_rel(plot, out)}" alt="training curves">')
    clips = []
    for entry, info in loaded:
        for episode in info.get("episodes", []):
            if episode.get("video"):
                video = Path(entry.path) / "videos" / episode["video"]
                if video.exists():
                    flags = ", ".join(k for k, v in episode["flags"].items() if v) or "no flag"
                    caption = (
                        f"{entry.label}, {entry.task}: episode {episode['index']} "
                        f"(seed {episode['seed']}): {flags}"
                    )
                    clips.append(
                        f'<figure><video controls preload="auto" src="{_rel(video, out)}">'
                        f"</video><figcaption>{html.escape(caption)}</figcaption></figure>"
                    )
    if clips:
        parts.append(
            "<h2>Rollouts</h2><p>Human demo | robot head view | the policy's "
            "sub-goal (when it has one).</p>"
        )
        parts.append('<div class="videos">' + "".join(clips) + "</div>")
    page = (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>\n"
        + "\n".join(parts)
        + '\n<pre id="media-check" hidden></pre>\n'
        + f"<script>{_SCRIPT}</script>\n</body></html>\n"
    )
    path = out / "report.html"
    tmp = out / "report.html.tmp"
    tmp.write_text(page)
    os.replace(tmp, path)
    return path


# ---------------------------------------------------------------------------- browser
def find_chromium() -> str | None:
    """The Chromium (or Chrome) executable on PATH, or ``None``."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def browser_check(
    page: str | Path,
    screenshot: str | Path | None = None,
    chromium: str | None = None,
    budget_ms: int = 15000,
    window: tuple[int, int] = (1200, 2400),
) -> dict:
    """Load a report in headless Chromium; the page's own media record, plus a screenshot.

    Returns ``{"videos": {src: {"duration", "width", "error"}}, "images": {src:
    {"width"}}, "done": bool}`` as the page's script wrote it once every video and image
    loaded or failed (``done`` is false if that took longer than ``budget_ms`` of the
    page's virtual time).

    Raises:
        FileNotFoundError: if no Chromium is installed (``apt-get install chromium``).
        RuntimeError: if Chromium fails or the page holds no record.

    """
    chromium = chromium or find_chromium()
    if chromium is None:
        raise FileNotFoundError("no chromium on PATH: install it (apt-get install chromium)")
    url = Path(page).resolve().as_uri()
    with tempfile.TemporaryDirectory(prefix="baxter-report-") as profile:
        base = [
            chromium,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--mute-audio",
            f"--user-data-dir={profile}",
            f"--virtual-time-budget={int(budget_ms)}",
        ]
        dom = subprocess.run(
            [*base, "--dump-dom", url], capture_output=True, text=True, timeout=120
        )
        if dom.returncode != 0:
            raise RuntimeError(f"chromium failed on {page} ({dom.returncode}): {dom.stderr[-800:]}")
        if screenshot is not None:
            shot = subprocess.run(
                [
                    *base,
                    f"--window-size={window[0]},{window[1]}",
                    f"--screenshot={Path(screenshot).resolve()}",
                    url,
                ],
                capture_output=True,
                text=True,
                timeout=120,
            )
            if shot.returncode != 0 or not Path(screenshot).exists():
                raise RuntimeError(f"chromium wrote no screenshot of {page}: {shot.stderr[-800:]}")
    start = dom.stdout.find('id="media-check"')
    if start < 0:
        raise RuntimeError(f"{page} has no #media-check element: not a report of this module")
    text = dom.stdout[dom.stdout.index(">", start) + 1 : dom.stdout.index("</pre>", start)]
    if not text.strip():
        return {"videos": {}, "images": {}, "done": False}
    return json.loads(html.unescape(text))
