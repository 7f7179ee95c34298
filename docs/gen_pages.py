"""The manual's pages that are made from the code (mkdocs-gen-files runs this at every build).

Pages written by hand would drift from what they describe, so three parts of the manual are
generated:

* ``envs/<task>.md``: one page per task of :data:`baxter_imitate.envs.LATEST_IDS`, from the
  newest version's class docstring (its Description, Observation Space, Action Space,
  Success and Version History sections), with every registered version of the task from
  :data:`baxter_imitate.envs.ENVS` and the task's picture when ``docs/images/envs/<task>.png``
  exists. A task added to the registry gets its page at the next build; ``envs/index.md``'s
  ``<!-- registered-envs -->`` line becomes the table of every registered id.
* ``recipes.md``: each learned method's recipe from :mod:`baxter_imitate.learning.recipes`.
* ``reference/``: one API page per package, every module's docstrings through
  mkdocstrings, read from the tree ``docs/hooks.py`` lays out.

A page's ``<!-- readme: NAME -->`` line becomes the README's region between
``<!-- NAME:start`` and ``<!-- NAME:end -->`` (the plug-in example a test runs from the
README, the results block ``benchmarks/paper_tables.py`` writes there), so each is kept once.
"""

from __future__ import annotations

import importlib
import inspect
import os
import re
import sys
from pathlib import Path

import mkdocs_gen_files

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS))
import rst_roles  # noqa: E402  (docs/rst_roles.py, the API reference's role converter)

README = DOCS.parent / "README.md"
MIRROR = DOCS.parent / "build" / "docs-api-src"  # docs/hooks.py writes it first
SECTION = re.compile(r"^([A-Z][\w ]*):$")


# ---------------------------------------------------------------------------- docstrings
def markdown_of(docstring: str, heading: str = "##") -> str:
    """A Google-style docstring as Markdown: its sections as headings, RST code as code."""
    lines = inspect.cleandoc(docstring).splitlines()
    out, in_section = [], False
    for line in lines:
        match = SECTION.match(line)
        if match:
            out += ["", f"{heading} {match.group(1)}", ""]
            in_section = True
            continue
        if in_section and line.startswith("    "):
            line = line[4:]
        out.append(line)
    text = "\n".join(out)
    text = rst_roles.to_markdown(text)
    return re.sub(r"``([^`]+)``", r"`\1`", text).strip() + "\n"


# ---------------------------------------------------------------------------- environments
def _env_class(entry_point: str):
    module, name = entry_point.split(":")
    return getattr(importlib.import_module(module), name)


def env_pages() -> None:
    """``envs/<task>.md`` for every task, and the registered ids into ``envs/index.md``."""
    from baxter_imitate.envs import ENVS, LATEST_IDS

    classes = {env_id: _env_class(entry) for env_id, entry in ENVS.items()}
    summary = ["* [Overview](index.md)"]
    rows = ["| id | task | version | class | newest |", "|---|---|---|---|---|"]
    for env_id, cls in classes.items():
        newest = "yes" if LATEST_IDS.get(cls.task) == env_id else ""
        path = f"{cls.__module__}.{cls.__name__}"
        rows.append(
            f"| `{env_id}` | [{cls.task}]({cls.task}.md) | v{cls.version} | "
            f"[`{cls.__name__}`][{path}] | {newest} |"
        )
    for task, env_id in LATEST_IDS.items():
        if env_id not in classes:
            raise ValueError(f"LATEST_IDS names {env_id} for {task!r}; ENVS does not register it")
        cls = classes[env_id]
        summary.append(f"* [{task.capitalize()}]({task}.md)")
        doc = inspect.getdoc(cls) or "(no docstring)"
        title, _, body = doc.partition("\n")
        picture = DOCS / "images" / "envs" / f"{task}.png"
        if picture.exists():
            figure = (
                f"![{task}: the scene from the robot's head camera and the third-person "
                f"camera, the robot acting and the person acting](../images/envs/{task}.png)"
            )
        else:
            figure = (
                f'!!! note "No picture yet"\n    `python docs/make_images.py --tasks {task}` '
                f"renders this task's contact sheet into `docs/images/envs/{task}.png`."
            )
        versions = [i for i, c in classes.items() if c.task == task]
        page = [
            f"# {task.capitalize()}: `{env_id}`",
            "",
            title.strip(),
            "",
            figure,
            "",
            "```python",
            "import gymnasium as gym",
            "import baxter_imitate",
            "",
            f'env = gym.make("{env_id}")  # registered by `import baxter_imitate`',
            "```",
            "",
            "Registered versions: "
            + ", ".join(f"`{i}`" for i in versions)
            + f" (the newest, `{env_id}`, is described here).",
            "",
            markdown_of(body, "##"),
            f"API: [`{cls.__name__}`][{cls.__module__}.{cls.__name__}] and the base class "
            "[`BaxterImitateEnv`][baxter_imitate.envs.base.BaxterImitateEnv].",
            "",
        ]
        with mkdocs_gen_files.open(f"envs/{task}.md", "w") as f:
            f.write("\n".join(page))
        mkdocs_gen_files.set_edit_path(f"envs/{task}.md", Path(inspect.getfile(cls)).as_posix())
    with mkdocs_gen_files.open("envs/SUMMARY.md", "w") as f:
        f.write("\n".join(summary) + "\n")
    overview = (DOCS / "envs" / "index.md").read_text()
    with mkdocs_gen_files.open("envs/index.md", "w") as f:
        f.write(overview.replace("<!-- registered-envs -->", "\n".join(rows)))


# ---------------------------------------------------------------------------- recipes
def _fields(fields) -> str:
    return ", ".join(f"`{k}={v!r}`" for k, v in fields) or "the preset's"


def recipes_page() -> None:
    """``recipes.md``: the data files and every recipe's stages, from the recipes module."""
    from baxter_imitate.learning import recipes as rc

    doc = markdown_of(rc.__doc__, "##").split("\n", 1)[1]
    lines = [
        "# Recipes",
        "",
        "This page is generated from [`baxter_imitate.learning.recipes`]"
        "[baxter_imitate.learning.recipes] at every build: it is what "
        "`python benchmarks/paper_tables.py` runs.",
        "",
        doc,
        f"Budget: **{rc.BUDGET_S} s** of wall time per (method, task, seed) at "
        f"{rc.THREADS} torch thread; training seeds {', '.join(map(str, rc.SEEDS))}; "
        f"selection on the first {rc.VAL_EPISODES} `val` episodes, report on "
        f"{rc.TEST_EPISODES} `test` episodes.",
        "",
        "## Data files",
        "",
        "| file | task | seed | train / val / test | action noise | command |",
        "|---|---|---|---|---|---|",
    ]
    for d in rc.DATA_FILES.values():  # the recipes' files, then task transfer's
        lines.append(
            f"| `{d.name}.h5` | {d.task} | {d.seed} | {' / '.join(map(str, d.counts))} | "
            f"{d.action_noise:g} deg | `{d.command()}` |"
        )
    lines += ["", "## Recipes", ""]
    for r in [*rc.RECIPES.values(), *rc.TRANSFER_RECIPES.values(), rc.TRANSFER_HIERARCHY]:
        seeds = ", ".join(map(str, r.seeds or rc.SEEDS))
        table = "Table 3: `benchmarks/task_transfer.py`" if r.task == rc.TRANSFER else "Table 1"
        scored = f"policy `{r.policy}`" if r.policy else f"scored offline only ({table})"
        if r is rc.TRANSFER_HIERARCHY:
            scored += (
                " in closed loop on the held-out tasks (`benchmarks/task_transfer.py "
                "--closed-loop`), each stage's `best.pt`: nothing competes on val"
            )
        if r.select_epochs:
            scored += f"; epochs {', '.join(map(str, r.select_epochs))} compete on val"
        lines += [
            f"### `{r.name}`",
            "",
            f"{scored}; seeds {seeds}; reported with action help "
            f"{', '.join(f'`{h}`' for h in r.report_help)}, selected with "
            f"`{r.select_help}`; data {', '.join(f'`{d.name}`' for d in r.files())}.",
            "",
            "| stage | model | fields over `cpu` | epochs | steps per epoch | tasks' shares "
            "| reads |",
            "|---|---|---|---|---|---|---|",
        ]
        for s in r.stages:
            reads = ", ".join(f"`{field}` = {stage}'s best" for field, stage in s.reads) or "-"
            shares = "even" if s.balance_tasks else "by samples"
            lines.append(
                f"| {s.name} | `{s.trainable}` | {_fields(s.fields)} | "
                f"{s.epochs or 'preset'} | {s.steps_per_epoch or 'all'} | {shares} | {reads} |"
            )
        if r.policy_options:
            lines += ["", f"Policy options: {_fields(r.policy_options)}."]
        lines.append("")
    with mkdocs_gen_files.open("recipes.md", "w") as f:
        f.write("\n".join(lines))
    mkdocs_gen_files.set_edit_path("recipes.md", "baxter_imitate/learning/recipes.py")


# ---------------------------------------------------------------------------- reference
def modules() -> dict[str, list[str]]:
    """Every module of the installed layout, grouped by the package page it goes on."""
    pages: dict[str, list[str]] = {}
    for folder, dirs, files in os.walk(MIRROR, followlinks=True):
        dirs[:] = sorted(d for d in dirs if d not in ("__pycache__", "assets"))  # assets: data
        package = ".".join(Path(folder).relative_to(MIRROR).parts)
        if "__init__.py" not in files:
            continue
        page = package if package.count(".") < 2 else package.rsplit(".", 1)[0]
        for name in sorted(files):
            if name.endswith(".py"):
                module = package if name == "__init__.py" else f"{package}.{name[:-3]}"
                pages.setdefault(page, []).append(module)
    return dict(sorted(pages.items()))


def reference_pages() -> None:
    """``reference/<package>.md``: each module's docstrings, one page per package."""
    summary = []
    for page, names in modules().items():
        slug = page.removeprefix("baxter_imitate").lstrip(".") or "baxter_imitate"
        summary.append(f"* [{page}]({slug}.md)")
        body = [f"# `{page}`", ""]
        for name in sorted(names, key=lambda n: (n != page, n)):
            body += [f"::: {name}", "    options:", "      show_submodules: false", ""]
        with mkdocs_gen_files.open(f"reference/{slug}.md", "w") as f:
            f.write("\n".join(body))
    with mkdocs_gen_files.open("reference/SUMMARY.md", "w") as f:
        f.write("\n".join(summary) + "\n")


# ---------------------------------------------------------------------------- README regions
def readme_region(name: str) -> str:
    """The README's text between ``<!-- NAME:start ...-->`` and ``<!-- NAME:end -->``.

    Raises:
        ValueError: if the README has no such region.

    """
    text = README.read_text()
    match = re.search(rf"<!-- {name}:start[^>]*-->\n(.*?)<!-- {name}:end -->", text, re.S)
    if match is None:
        raise ValueError(f"README.md has no <!-- {name}:start --> ... <!-- {name}:end --> region")
    return match.group(1).strip() + "\n"


def readme_includes() -> None:
    """Put the README's regions into the pages that name them."""
    for path in sorted(DOCS.rglob("*.md")):
        text = path.read_text()
        names = re.findall(r"^<!-- readme: ([\w-]+) -->$", text, re.M)
        for name in names:
            text = text.replace(f"<!-- readme: {name} -->", readme_region(name))
        if names:
            with mkdocs_gen_files.open(path.relative_to(DOCS).as_posix(), "w") as f:
                f.write(text)


readme_includes()
env_pages()
recipes_page()
reference_pages()
