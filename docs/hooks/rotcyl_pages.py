"""The generated parts of the documentation site (a MkDocs hook, see ``mkdocs.yml``).

Nothing here is typed by hand: each table is made from the code it documents.

* ``<!-- rotcyl: cli -->`` (``cli.md``): every command with its usage and options, from the
  command table (``rotcyl.cli.commands``) through the parser ``rotcyl`` runs;
* ``<!-- rotcyl: configuration -->`` (``configuration.md``): every key with its unit,
  range, default and meaning, from the section models (``rotcyl.config.keys``);
* ``<!-- rotcyl: columns -->`` and ``<!-- rotcyl: metrics -->`` (``columns.md``): every
  column of every CSV file rotcyl writes and every metric name the design studies accept,
  from the registries (``rotcyl.columns``, ``rotcyl.metrics``);
* ``<!-- rotcyl: reference -->`` (``reference.md``): one mkdocstrings entry per public
  name of ``rotcyl`` (a name without a docstring fails the build);
* the gallery (``gallery/``): each script of ``docs/examples/gallery/`` and
  ``docs/examples/quickstart.py`` is run when the site is built, and its page shows its
  text, its code, what it printed and the figures it wrote (``gallery_runner.py``: each
  script in a fork of one process that has imported rotcyl, two at a time).

The functions that make the markdown are plain functions of this module, so the tests
check the pages without building the site.
"""

from __future__ import annotations

import inspect
import json
import logging
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

LOG = logging.getLogger("mkdocs.plugins.rotcyl")
DOCS = Path(__file__).resolve().parents[1]
GALLERY = DOCS / "examples" / "gallery"
QUICKSTART = DOCS / "examples" / "quickstart.py"
#: Longest a gallery script may run when the site is built [s].
SCRIPT_TIMEOUT = 600


#: A Sphinx role of a docstring (``:mod:`rotcyl.x```, ``:func:`f```): its name in code.
_ROLE = re.compile(r":(?:mod|func|class|meth|attr|data|obj):`~?([^`]+)`")


def _cell(text: Any) -> str:
    """Text for a markdown table cell: one line, pipes escaped, docstring roles as code."""
    return _ROLE.sub(r"`\1`", " ".join(str(text).split())).replace("|", "\\|")


def _code(text: str) -> str:
    return f"`{text}`" if text else ""


# --------------------------------------------------------------------------- the CLI


def cli_markdown() -> str:
    """Every command of ``rotcyl``: its help line, usage and a table of its arguments."""
    import argparse

    from rotcyl.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {c.dest: c.help for c in sub._choices_actions}
    out: list[str] = []
    for name, command in sub.choices.items():
        out += [f"### `rotcyl {name}`", "", _cell(helps.get(name, "")), ""]
        usage = command.format_usage().removeprefix("usage: ").strip()
        out += ["```text", usage, "```", ""]
        rows = []
        for action in command._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            flags = ", ".join(action.option_strings) or action.dest.upper()
            if action.choices:
                allowed = ", ".join(str(c) for c in action.choices)
            elif action.metavar:
                allowed = str(action.metavar)
            elif action.nargs == 0:
                allowed = "(a flag)"
            else:
                allowed = ""
            default = action.default
            shown = (
                ""
                if default in (None, False, [], argparse.SUPPRESS)
                else str(default)
            )
            required = "yes" if action.required or not action.option_strings else ""
            rows.append(
                f"| `{flags}` | {_cell(allowed)} | {_cell(shown)} | {required} | "
                f"{_cell(action.help or '')} |"
            )
        if rows:
            out += ["| argument | values | default | required | what |", "|---|---|---|---|---|"]
            out += rows
        out.append("")
    return "\n".join(out)


# --------------------------------------------------------------------------- configuration


def configuration_markdown() -> str:
    """Every key of every section: unit, allowed values, default and meaning."""
    from rotcyl.config.keys import key_docs, section_docs

    by_section: dict[str, list[Any]] = {}
    for doc in key_docs().values():
        by_section.setdefault(doc.section, []).append(doc)
    notes = section_docs()
    out: list[str] = []
    for section, docs in by_section.items():
        out += [f"### `[{section}]`", "", _cell(notes.get(section, "")), ""]
        out += ["| key | unit | allowed | default | meaning |", "|---|---|---|---|---|"]
        for doc in docs:
            if doc.kind in ("number", "integer"):
                unit = doc.unit or ""
            elif doc.kind == "flag":
                unit = "true/false"
            elif doc.kind == "text":
                unit = "name"
            else:
                unit = ""
            out.append(
                f"| `{doc.name}` | {_cell(unit)} | {_cell(doc.allowed)} | "
                f"{_cell(doc.default or 'required')} | {_cell(doc.meaning)} |"
            )
        out.append("")
    return "\n".join(out)


# --------------------------------------------------------------------------- columns, metrics


def _column_rows(table: Iterable[tuple[str, Any]]) -> list[str]:
    rows = ["| column | unit | quantity | meaning |", "|---|---|---|---|"]
    for name, info in table:
        rows.append(
            f"| `{name}` | {_cell(info.unit)} | {_cell(info.quantity)} | {_cell(info.meaning)} |"
        )
    return rows


def columns_markdown() -> str:
    """Every column of every CSV file: the time series, each study's files, the patterns."""
    from rotcyl import columns, metrics

    out = [
        "### Time series (`timeseries.csv`, `timeseries_rigid.csv`, `timeseries_mbs.csv`, "
        "`shaking.csv`'s sources)",
        "",
        "Every model writes the base columns in this order, then the columns of its model "
        "and drive.",
        "",
        *_column_rows(columns.COLUMNS.items()),
        "",
        "Each chamber i = 1, 2 of the compressed-air drive adds:",
        "",
    ]
    out += _column_rows(
        (f"{prefix}1, {prefix}2", columns.Column(unit, kind, meaning.format(i="i")))
        for prefix, unit, kind, meaning in columns._CHAMBER
    )
    out.append("")
    for file_name, table in columns.STUDY_COLUMNS.items():
        out += [f"### `{file_name}`", "", *_column_rows(table.items())]
        patterns = [p for p in columns._STUDY_PATTERNS if p[0] == file_name]
        for _, regex, unit, kind, meaning in patterns:
            shown = re.sub(r"\(\\w\+\)|\(\\d\+\)", "<name>", regex)
            out.append(
                f"| `{shown}` | {_cell(unit)} | {_cell(kind)} | {_cell(meaning.format('<name>'))} |"
            )
        out.append("")
    for file_name, table in metrics.DESIGN_COLUMNS.items():
        out += [f"### `{file_name}`", ""]
        if file_name == "sweep.csv":
            out += [
                "The same table is `samples.csv` of `rotcyl sensitivity`. Between `design` "
                "and `status`: one column per varied config key (its unit and meaning in "
                "the [configuration](configuration.md#every-key)), then one per metric "
                "(its unit and meaning [below](#metrics)).",
                "",
            ]
        if file_name == "history.csv":
            out += [
                "One row per evaluation of `rotcyl optimize`: the varied keys, the "
                "metrics (objective and constraints), then these columns.",
                "",
            ]
        out += [*_column_rows(table.items()), ""]
    out += [
        "### `residuals_<record>.csv` (identify)",
        "",
        "The abscissa (`t` [s], `speed_rad_s` [rad/s] or `angle_rad` [rad]), then for each "
        "channel of the record (a time-series column or `mean_torque`, `air_flow`, "
        "`free_air_consumption`, `p`) `<channel>_measured`, `_sigma`, `_initial`, "
        "`_fitted`, `_residual` in the channel's unit and `_normalized` [-].",
        "",
    ]
    return "\n".join(out)


def metrics_markdown() -> str:
    """Every metric name ``sweep``, ``sensitivity`` and ``optimize`` accept."""
    from rotcyl import metrics

    out = [
        "A metric is `signals.<column>.<statistic>`, a statistic of one time-series "
        "column (any column [above](#time-series-timeseriescsv-timeseries_rigidcsv-"
        "timeseries_mbscsv-shakingcsvs-sources)), or a number of the run's "
        "`summary.json` by its dotted path.",
        "",
        "| statistic | unit | meaning |",
        "|---|---|---|",
    ]
    for stat, (unit, text) in metrics.STATISTICS.items():
        out.append(f"| `signals.<column>.{stat}` | {unit or 'the column'} | {_cell(text)} the column |")
    out += ["", *_column_rows(metrics.SUMMARY_METRICS.items())]
    for regex, unit, kind, meaning in metrics._METRIC_PATTERNS:
        shown = regex.replace("\\.", ".").replace("(\\w+)", "<couple>")
        out.append(f"| `{shown}` | {_cell(unit)} | {_cell(kind)} | {_cell(meaning.format('<couple>'))} |")
    out[out.index("| column | unit | quantity | meaning |")] = "| metric | unit | quantity | meaning |"
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------- API reference

#: The groups of the reference, by the kind of public name.
GROUPS: tuple[tuple[str, Callable[[str, Any], bool]], ...] = (
    ("Configuration", lambda n, o: n in ("preset", "load_config", "preset_config", "preset_names", "EngineConfig")),
    ("Runs", lambda n, o: n in ("simulate", "simulate_many", "simulate_steps", "Run", "SimulationResult", "Outcome", "RigidBatch", "Saveable")),
    ("Errors", lambda n, o: inspect.isclass(o) and issubclass(o, Exception)),
    ("Studies", lambda n, o: inspect.isfunction(o)),
    ("Results of the studies", lambda n, o: inspect.isclass(o)),
)


def public_names() -> list[str]:
    """Every public name of ``rotcyl`` (its ``__all__``)."""
    import rotcyl

    return list(rotcyl.__all__)


def _path(name: str, obj: Any) -> str:
    """The dotted path mkdocstrings finds ``name`` at (where it is defined)."""
    module = getattr(obj, "__module__", None) or "rotcyl"
    return f"{module}.{getattr(obj, '__qualname__', name)}"


def reference_markdown() -> str:
    """One mkdocstrings entry per public name, in groups.

    Raises
    ------
    RuntimeError
        A public name without a docstring (an undocumented public name fails the build).
    """
    import rotcyl

    placed: dict[str, list[str]] = {title: [] for title, _ in GROUPS}
    undocumented = []
    for name in sorted(public_names(), key=str.lower):
        obj = getattr(rotcyl, name)
        if not inspect.getdoc(obj):
            undocumented.append(name)
        title = next(t for t, test in GROUPS if test(name, obj) or t == GROUPS[-1][0])
        placed[title].append(name)
    if undocumented:
        raise RuntimeError(f"public names without a docstring: {', '.join(undocumented)}")
    out: list[str] = []
    for title, names in placed.items():
        if not names:
            continue
        out += [f"## {title}", ""]
        for name in names:
            obj = getattr(rotcyl, name)
            out += [
                f"### `rotcyl.{name}`",
                "",
                f"::: {_path(name, obj)}",
                "    options:",
                "      show_root_heading: false",
                "      show_root_toc_entry: false",
                "",
            ]
    return "\n".join(out)


# --------------------------------------------------------------------------- gallery


def gallery_scripts() -> list[Path]:
    """The quick start, then every script of ``docs/examples/gallery/`` by name."""
    return [QUICKSTART, *sorted(GALLERY.glob("*.py"))]


def _script_text(path: Path) -> tuple[str, str, str]:
    """``(title, text, code)`` of a gallery script: its docstring's first line, the rest of
    the docstring, and the code after it (the quick start's jupytext cells as they are)."""
    source = path.read_text(encoding="utf-8")
    if path == QUICKSTART:
        return "Quick start", "The Python front door in a few minutes (`docs/examples/quickstart.py`).", source
    doc = inspect.cleandoc(re.match(r'\s*"""(.*?)"""', source, re.S).group(1))
    title, _, text = doc.partition("\n")
    code = source[source.index('"""', source.index('"""') + 3) + 3 :].strip("\n")
    return title.strip().rstrip("."), text.strip(), code


def run_scripts(paths: list[Path], outs: list[Path]) -> list[tuple[str, list[Path]]]:
    """Run the gallery scripts, each with its output folder; ``(printed text, figures)`` of
    each, in order (``gallery_runner.py``: forks of one process that has imported rotcyl,
    two at a time).

    Raises
    ------
    RuntimeError
        A script failed (its last lines of error output in the message).
    """
    logs = Path(tempfile.mkdtemp(prefix="rotcyl-gallery-logs-"))
    _WORK.append(logs)
    tasks = []
    for i, (path, out) in enumerate(zip(paths, outs, strict=True)):
        out.mkdir(parents=True, exist_ok=True)
        (logs / str(i)).mkdir()
        tasks.append({"script": str(path), "out": str(out), "log": str(logs / str(i))})
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).with_name("gallery_runner.py"))],
        input=json.dumps({"tasks": tasks, "timeout": SCRIPT_TIMEOUT}),
        env={**os.environ, "MPLBACKEND": "Agg"},
        capture_output=True,
        text=True,
        timeout=SCRIPT_TIMEOUT * len(tasks),
        check=False,
    )
    if proc.returncode != 0:
        tail = "\n".join(proc.stderr.strip().splitlines()[-8:])
        raise RuntimeError(f"the gallery runner failed:\n{tail}")
    found = []
    for path, out, result in zip(paths, outs, json.loads(proc.stdout), strict=True):
        if result["code"] != 0:
            tail = "\n".join(result["stderr"].strip().splitlines()[-8:])
            raise RuntimeError(f"gallery script {path.name} failed:\n{tail}")
        figures = sorted(p for p in out.rglob("*") if p.suffix in (".png", ".svg"))
        found.append((result["stdout"], figures))
    return found


def gallery_page(path: Path, printed: str, figures: list[Path], out: Path, slug: str) -> str:
    """The markdown of one gallery page; figures are linked as ``slug/<file>``."""
    title, text, code = _script_text(path)
    lines = [f"# {title}", "", text, ""]
    for fig in figures:
        rel = fig.relative_to(out).as_posix()
        lines += [f"![{rel}]({slug}/{rel})", ""]
    lines += ["```python", code, "```", ""]
    if printed.strip():
        lines += ["It prints:", "", "```text", printed.rstrip(), "```", ""]
    lines += [f"Run it yourself: `python docs/examples/{path.relative_to(DOCS / 'examples').as_posix()}`.", ""]
    return "\n".join(lines)


def _gallery_index(entries: list[tuple[str, str, str]]) -> str:
    lines = [
        "# Gallery",
        "",
        "Short scripts, one per study, each run when this site is built: every figure below "
        "is what the script drew, and every number what it printed. Each script writes "
        "into `$ROTCYL_GALLERY_OUT` (or a new temporary folder).",
        "",
        "| example | what it shows |",
        "|---|---|",
    ]
    lines += [f"| [{title}]({slug}.md) | {_cell(text.split('. ')[0])} |" for slug, title, text in entries]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- the notebook

NOTEBOOK = DOCS / "examples" / "quickstart.ipynb"


def script_cells(text: str) -> list[tuple[str, str]]:
    """The cells of a jupytext percent-format script: ``[("markdown" | "code", source)]``."""
    body = text.split("# ---\n", 2)[2] if text.startswith("# ---\n") else text
    cells = []
    for chunk in re.split(r"^# %%", body, flags=re.M)[1:]:
        header, _, rest = chunk.partition("\n")
        rest = rest.strip("\n")
        if header.strip() == "[markdown]":
            lines = [ln[2:] if ln.startswith("# ") else ln.lstrip("#") for ln in rest.splitlines()]
            cells.append(("markdown", "\n".join(lines)))
        else:
            cells.append(("code", rest))
    return cells


def notebook_from_script(path: Path = QUICKSTART) -> Any:
    """The notebook of a percent-format script (``quickstart.ipynb`` is this of the quick
    start; ``python docs/hooks/rotcyl_pages.py`` writes it again)."""
    import nbformat

    make = {"markdown": nbformat.v4.new_markdown_cell, "code": nbformat.v4.new_code_cell}
    cells = [make[kind](source) for kind, source in script_cells(path.read_text(encoding="utf-8"))]
    metadata = {
        "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
        "language_info": {"name": "python"},
    }
    return nbformat.v4.new_notebook(cells=cells, metadata=metadata)


def changelog_markdown() -> str:
    """The project's ``CHANGELOG.md`` (its first heading dropped: the page has its own)."""
    text = (DOCS.parent / "CHANGELOG.md").read_text(encoding="utf-8")
    return text.split("\n", 1)[1] if text.startswith("# ") else text


# --------------------------------------------------------------------------- the hook

_MARKERS: dict[str, Callable[[], str]] = {
    "cli": cli_markdown,
    "configuration": configuration_markdown,
    "columns": columns_markdown,
    "metrics": metrics_markdown,
    "reference": reference_markdown,
    "changelog": changelog_markdown,
}
_WORK: list[Path] = []


def on_files(files: Any, config: Any) -> Any:
    """Run the gallery scripts and add their pages and figures to the site."""
    from mkdocs.structure.files import File

    work = Path(tempfile.mkdtemp(prefix="rotcyl-gallery-"))
    _WORK.append(work)
    entries = []
    scripts = gallery_scripts()
    slugs = [path.stem.replace("_", "-") for path in scripts]
    LOG.info("rotcyl gallery: running %d scripts", len(scripts))
    ran = run_scripts(scripts, [work / slug for slug in slugs])
    for path, slug, (printed, figures) in zip(scripts, slugs, ran, strict=True):
        out = work / slug
        page = gallery_page(path, printed, figures, out, slug)
        files.append(File.generated(config, f"gallery/{slug}.md", content=page))
        for fig in figures:
            rel = fig.relative_to(out).as_posix()
            files.append(File.generated(config, f"gallery/{slug}/{rel}", abs_src_path=str(fig)))
        title, text, _ = _script_text(path)
        entries.append((slug, title, text))
    files.append(File.generated(config, "gallery/index.md", content=_gallery_index(entries)))
    return files


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Replace each ``<!-- rotcyl: NAME -->`` marker by its generated markdown."""

    def fill(match: re.Match[str]) -> str:
        return _MARKERS[match.group(1)]()

    return re.sub(r"<!-- rotcyl: (\w+) -->", fill, markdown)


def on_post_build(config: Any) -> None:
    """Remove the gallery's working folders."""
    while _WORK:
        shutil.rmtree(_WORK.pop(), ignore_errors=True)


if __name__ == "__main__":  # pragma: no cover - writes docs/examples/quickstart.ipynb
    import nbformat

    nbformat.write(notebook_from_script(), NOTEBOOK)
