"""Output folders that never destroy a user's files.

Every command that writes a folder goes through :func:`plan_output` (all checks, before
any computation) and then :func:`output_folder` (build in a hidden temporary sibling,
move into place when complete). The rules, for ``--out DIR``:

- ``DIR`` does not exist: it is created, with any missing parents (removed again if the
  run fails).
- ``DIR`` exists and is empty: it is filled.
- ``DIR`` holds an earlier rotcyl output: refused unless ``overwrite``; then it is
  replaced atomically. An earlier rotcyl output is a folder whose manifest
  (:data:`MANIFEST_NAME`) lists every file in it, each unchanged since rotcyl wrote it
  (size and SHA-256).
- ``DIR`` holds anything else: refused, whatever the flags.
- ``DIR`` is ``.``, ``/``, the home folder, the working folder or one of its parents, a
  symbolic link, an existing file, or the folder that holds an input of the run: refused.

Every finished folder carries the manifest (command line, rotcyl version, commit when run
from a git checkout, time, the resolved config file, every file with its size and hash,
and the unit and meaning of every column of every CSV file), and ``report.html``, the
folder as one self-contained page (:mod:`rotcyl.output.report_html`). A temporary folder carries a marker naming its process; a later run removes the
temporaries of processes that are gone, and only those (never a folder without the
marker). Files and folders follow the user's umask.

Longer than 400 lines: the refusal rules of :func:`plan_output`, the manifest
:func:`write_manifest` writes and the check of an earlier output
(:func:`rotcyl_output_defect`) are one safety contract: a folder is replaced only if its
manifest matches, so the writer and its checker stay together.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import datetime as _dt
import errno
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rotcyl.columns import csv_columns_document
from rotcyl.config.parameters import EngineConfig, to_toml
from rotcyl.config.text import MAX_TABLE_BYTES, read_input_bytes
from rotcyl.errors import ConfigError, OutputError
from rotcyl.output.writers import version, write_text_atomic

#: The manifest every output folder carries.
MANIFEST_NAME = "rotcyl.json"
#: The resolved configuration every run folder carries.
CONFIG_NAME = "config.toml"
#: Format of the manifest.
MANIFEST_FORMAT = 1
#: What the manifest and report.html say of a folder written without figures.
NO_FIGURES = "not drawn (figures=False, --no-figures)"
#: The marker inside a temporary folder (removed before the folder is moved into place).
PARTIAL_MARKER = ".rotcyl-partial"
_TMP_PREFIX = ".rotcyl-tmp-"
_OLD_PREFIX = ".rotcyl-old-"
#: Errors of writing the folder (a full disk, a quota, a read-only mount, permissions):
#: user errors. Any other OSError of the computation inside propagates unchanged.
_WRITE_ERRORS = frozenset(
    {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.ENAMETOOLONG,
     errno.EIO, errno.EFBIG, errno.EMLINK, errno.ENOTEMPTY, errno.EEXIST}
)


@dataclass(frozen=True)
class OutputPlan:
    """A checked output folder: where, and whether an earlier rotcyl output is replaced.

    Attributes
    ----------
    target : Path
        The folder, absolute.
    option : str
        How the folder was named to the user (the command line passes its option), for
        messages.
    replace : bool
        ``target`` holds an earlier rotcyl output that ``overwrite`` allowed to replace.
    argv : tuple of str
        The command line, for the manifest.
    config_source : str or None
        Where the configuration came from (a file or preset name), for the manifest.
    """

    target: Path
    option: str = "folder"
    replace: bool = False
    argv: tuple[str, ...] = ()
    config_source: str | None = None
    info: dict[str, Any] = field(default_factory=dict)
    #: Whether the folder's figures are drawn (False: ``figures=False`` / ``--no-figures``,
    #: which report.html and the manifest then say).
    figures: bool = True


def _quote(path: str | Path) -> str:
    text = str(path)
    return repr(text if len(text) <= 80 else text[:77] + "...")


def _refuse(option: str, path: str | Path, why: str) -> OutputError:
    return OutputError(f"{option} {_quote(path)} is refused: {why}")


def current_umask() -> int:
    """The process's file-mode creation mask, read without changing it where possible."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)  # pragma: no cover - no /proc: read by setting, then restore
    os.umask(mask)  # pragma: no cover
    return mask  # pragma: no cover


def _hash_file(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _listing(folder: Path) -> tuple[dict[str, Path], list[str]]:
    """Regular files under ``folder`` by relative path, and entries that are not plain."""
    files: dict[str, Path] = {}
    odd: list[str] = []
    for root, dirs, names in os.walk(folder, followlinks=False):
        base = Path(root)
        for d in dirs:
            if (base / d).is_symlink():
                odd.append(str((base / d).relative_to(folder)))
        for name in names:
            p = base / name
            rel = p.relative_to(folder).as_posix()
            if p.is_symlink() or not p.is_file():
                odd.append(rel)
            else:
                files[rel] = p
    return files, odd


def rotcyl_output_defect(folder: Path) -> str | None:
    """Why ``folder`` is not an untouched rotcyl output, or None when it is one."""
    manifest = folder / MANIFEST_NAME
    if not manifest.is_file() or manifest.is_symlink():
        return f"it has no {MANIFEST_NAME} manifest, so it is not a rotcyl output"
    try:  # read by the rules of every input file: regular, bounded (a manifest is small)
        raw = read_input_bytes(manifest, MANIFEST_NAME, MAX_TABLE_BYTES, "a manifest")
        doc = json.loads(raw.decode("utf-8"))
        listed = doc["files"]
        if not isinstance(listed, dict):
            raise TypeError
    except (ConfigError, ValueError, KeyError, TypeError, RecursionError):
        return f"its {MANIFEST_NAME} is not a rotcyl manifest"
    files, odd = _listing(folder)
    if odd:
        return f"it holds {_quote(odd[0])}, which rotcyl did not write"
    for rel, path in files.items():
        if rel == MANIFEST_NAME:
            continue
        entry = listed.get(rel)
        if not isinstance(entry, dict):
            return f"it holds {_quote(rel)}, which rotcyl did not write"
        if path.stat().st_size != entry.get("size") or _hash_file(path) != entry.get("sha256"):
            return f"{_quote(rel)} has been changed since rotcyl wrote it"
    return None


def _protected(target: Path) -> str | None:
    """Why ``target`` (absolute, resolved) may never be an output folder, or None."""
    cwd = Path.cwd().resolve()
    if target == Path(target.anchor):
        return "it is the root folder"
    with contextlib.suppress(RuntimeError, KeyError):
        if target == Path.home().resolve():
            return "it is the home folder"
    if target == cwd:
        return "it is the working folder"
    if cwd.is_relative_to(target):
        return "it holds the working folder"
    return None


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):  # pragma: no cover
        return 255


def plan_output(
    target: str | os.PathLike[str],
    *,
    overwrite: bool = False,
    inputs: Sequence[str | os.PathLike[str]] = (),
    option: str = "folder",
    argv: Sequence[str] = (),
    config_source: str | None = None,
    figures: bool = True,
) -> OutputPlan:
    """Check an output folder before any computation (see the module docstring).

    Parameters
    ----------
    target : path
        The output folder.
    overwrite : bool
        Replace an earlier rotcyl output (never anything else).
    inputs : sequence of path
        Files the run reads (the config): the folder may not hold them.
    option : str
        The option that named the folder, for messages.
    argv : sequence of str
        The command line, for the manifest.
    config_source : str, optional
        The config file or preset name, for the manifest.
    figures : bool
        The folder gets its figures; False (``--no-figures``) is recorded in the manifest
        and said in report.html.

    Raises
    ------
    OutputError
        One line naming the folder and why it is refused.
    """
    text = os.fspath(target)
    if text == "":
        raise OutputError(f"{option} '' is refused: allowed is the path of a new or empty folder")
    if "\x00" in text:
        raise _refuse(option, text, "it contains a NUL character")
    try:
        plan = _plan(text, overwrite, inputs, option, argv, config_source)
    except OutputError:
        raise
    except OSError as exc:
        raise _refuse(option, text, exc.strerror or str(exc)) from None
    return plan if figures else dataclasses.replace(plan, figures=False)


def _plan(
    text: str,
    overwrite: bool,
    inputs: Sequence[str | os.PathLike[str]],
    option: str,
    argv: Sequence[str],
    config_source: str | None,
) -> OutputPlan:
    raw = Path(text).expanduser()
    longest = max((len(part.encode()) for part in raw.parts), default=0)
    if longest > _name_max(_existing_ancestor(Path(os.path.abspath(raw)).parent)):
        raise _refuse(option, text, "a name in it is longer than the file system allows")
    if raw.is_symlink():
        raise _refuse(option, text, "it is a symbolic link: allowed is a real folder")
    absolute = Path(os.path.abspath(raw))
    resolved = absolute.resolve()
    why = _protected(resolved)
    if why is not None:
        raise _refuse(option, text, why)
    for item in inputs:
        src = Path(os.path.abspath(Path(item).expanduser())).resolve()
        if src.is_relative_to(resolved):
            raise _refuse(option, text, f"it holds the input {_quote(item)}")
    replace = False
    if resolved.exists() or absolute.exists():
        if not resolved.is_dir():
            raise _refuse(option, text, "it exists and is not a folder")
        entries = list(resolved.iterdir())
        if entries:
            defect = rotcyl_output_defect(resolved)
            if defect is not None:
                raise _refuse(option, text, f"it is not empty and {defect}; choose a new folder")
            if not overwrite:
                raise _refuse(
                    option, text, f"it holds an earlier rotcyl output: {replace_hint(option)}"
                )
            replace = True
        if not os.access(resolved, os.W_OK | os.X_OK):
            raise _refuse(option, text, "it is not writable")
    parent = _existing_ancestor(resolved.parent)
    if not parent.is_dir():
        raise _refuse(option, text, f"{_quote(parent)} in its path is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise _refuse(option, text, f"its folder {_quote(parent)} is not writable")
    return OutputPlan(
        target=resolved,
        option=option,
        replace=replace,
        argv=tuple(argv),
        config_source=config_source,
    )


def replace_hint(option: str) -> str:
    """How to replace an earlier rotcyl output, in the words of the interface that named it:
    ``add --overwrite`` for a command-line option (``--out``), else ``overwrite=True``."""
    if option.startswith("--"):
        return "add --overwrite to replace it"
    return "pass overwrite=True to replace it"


def _existing_ancestor(path: Path) -> Path:
    while not path.exists():
        path = path.parent
    return path


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _owner_pid(name: str) -> int | None:
    """The process id in a temporary's name (``<prefix><pid>-<random>``), or None."""
    for prefix in (_TMP_PREFIX, _OLD_PREFIX):
        if name.startswith(prefix):
            head = name[len(prefix) :].split("-", 1)[0]
            return int(head) if head.isdigit() else None
    return None


def sweep_stale(parent: Path) -> list[Path]:
    """Remove the temporaries that earlier rotcyl runs left in ``parent``; return them.

    A temporary is removed only when its name has rotcyl's prefix and a process id, the
    process no longer runs, it is a real folder (not a link), and it carries the marker
    rotcyl writes into a folder it builds (or, for a replaced output, an untouched
    manifest). The marker also names the host, so a shared folder's temporaries of other
    machines are left alone.
    """
    removed: list[Path] = []
    host = os.uname().nodename
    try:
        entries = list(parent.iterdir())
    except OSError:
        return removed
    for entry in entries:
        pid = _owner_pid(entry.name)
        if pid is None or entry.is_symlink() or not entry.is_dir():
            continue
        try:
            doc = json.loads((entry / PARTIAL_MARKER).read_text(encoding="utf-8"))
            ours = int(doc["pid"]) == pid and str(doc["host"]) == host
        except (OSError, ValueError, KeyError, TypeError):
            ours = entry.name.startswith(_OLD_PREFIX) and rotcyl_output_defect(entry) is None
        if not ours or _pid_alive(pid):
            continue
        shutil.rmtree(entry, ignore_errors=True)
        removed.append(entry)
    return removed


def _git_commit() -> str | None:
    """The commit of the rotcyl source when it runs from a git checkout, else None."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    commit = out.stdout.strip()
    return commit if out.returncode == 0 and len(commit) == 40 else None


def _mark(folder: Path) -> None:
    marker = {"pid": os.getpid(), "host": os.uname().nodename}
    (folder / PARTIAL_MARKER).write_text(json.dumps(marker), encoding="utf-8")


def _apply_umask(folder: Path) -> None:
    """Give ``folder`` and everything in it the modes the user's umask asks for."""
    mask = current_umask()
    os.chmod(folder, 0o777 & ~mask)
    for root, dirs, names in os.walk(folder):
        for d in dirs:
            os.chmod(Path(root) / d, 0o777 & ~mask)
        for n in names:
            os.chmod(Path(root) / n, 0o666 & ~mask)


def _csv_header(path: Path) -> list[str]:
    """The column names of a CSV file's first row."""
    with open(path, encoding="utf-8", newline="") as fh:
        return next(csv.reader(fh), [])


def write_manifest(folder: Path, plan: OutputPlan, extra: dict[str, Any] | None = None) -> None:
    """Write :data:`MANIFEST_NAME`: provenance and every file of ``folder`` with its hash."""
    files, _ = _listing(folder)
    doc: dict[str, Any] = {
        "format": MANIFEST_FORMAT,
        "written_by": "rotcyl",
        "rotcyl_version": version(),
        "commit": _git_commit(),
        "command_line": list(plan.argv),
        "time": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "config_source": plan.config_source,
        "config": CONFIG_NAME if (folder / CONFIG_NAME).is_file() else None,
        "files": {
            rel: {"size": p.stat().st_size, "sha256": _hash_file(p)}
            for rel, p in sorted(files.items())
            if rel not in (MANIFEST_NAME, PARTIAL_MARKER)
        },
        "columns": {
            rel: csv_columns_document(rel, _csv_header(p))
            for rel, p in sorted(files.items())
            if rel.endswith(".csv")
        },
    }
    if not plan.figures:
        doc["figures"] = NO_FIGURES
    if extra:
        doc.update(extra)
    write_text_atomic(folder / MANIFEST_NAME, json.dumps(doc, indent=2) + "\n")


def write_report(folder: Path, plan: OutputPlan) -> None:
    """Write ``report.html`` (:mod:`rotcyl.output.report_html`) from the files of ``folder``
    and the provenance the manifest will carry."""
    from rotcyl.output.report_html import write_report_html

    files, _ = _listing(folder)
    provenance = {
        "command_line": " ".join(plan.argv),
        "rotcyl_version": version(),
        "commit": _git_commit(),
        "time": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "config_source": plan.config_source,
    }
    if not plan.figures:
        provenance["figures"] = NO_FIGURES
    shown = {rel: p for rel, p in files.items() if rel not in (MANIFEST_NAME, PARTIAL_MARKER)}
    write_report_html(folder, provenance, shown, figures=plan.figures)


def _make_parents(folder: Path) -> list[Path]:
    """Create the missing folders up to ``folder``; return those made, outermost first."""
    missing: list[Path] = []
    p = folder
    while not p.exists():
        missing.append(p)
        p = p.parent
    made: list[Path] = []
    for d in reversed(missing):
        d.mkdir()
        made.append(d)
    return made


def _remove_made(made: list[Path]) -> None:
    for d in reversed(made):
        with contextlib.suppress(OSError):
            d.rmdir()


@contextlib.contextmanager
def output_folder(plan: OutputPlan) -> Iterator[Path]:
    """Build the output of ``plan`` in a temporary sibling; move it into place when done.

    The body writes into the yielded folder. On success the manifest is written, the
    modes follow the umask, and the folder replaces ``plan.target`` (empty, absent, or an
    earlier rotcyl output that the plan allowed to replace, checked again just before).
    On any exception, an interruption included, the temporary folder and any parents it
    created are removed and ``plan.target`` is left as it was.

    Raises
    ------
    OutputError
        When the folder cannot be created or written, or its target changed meanwhile.
    """
    target = plan.target
    made: list[Path] = []
    tmp: Path | None = None
    try:
        made = _make_parents(target.parent)
        sweep_stale(target.parent)
        tmp = Path(tempfile.mkdtemp(prefix=f"{_TMP_PREFIX}{os.getpid()}-", dir=target.parent))
        _mark(tmp)
    except OSError as exc:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        _remove_made(made)
        raise OutputError(
            f"{plan.option} {_quote(target)} cannot be written: {exc.strerror or exc}"
        ) from None
    try:
        yield tmp
        (tmp / PARTIAL_MARKER).unlink()
        write_report(tmp, plan)
        write_manifest(tmp, plan)
        _apply_umask(tmp)
        _move_into_place(tmp, plan)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        _remove_made(made)
        if isinstance(exc, OutputError) or exc.errno not in _WRITE_ERRORS:
            raise
        raise OutputError(
            f"{plan.option} {_quote(target)} cannot be written: {exc.strerror or exc}"
        ) from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        _remove_made(made)
        raise


def _move_into_place(tmp: Path, plan: OutputPlan) -> None:
    target = plan.target
    if target.is_symlink():
        raise _refuse(plan.option, target, "it became a symbolic link during the run")
    if target.exists() and any(target.iterdir()):
        defect = rotcyl_output_defect(target)
        if defect is not None or not plan.replace:
            why = defect or "an earlier rotcyl output appeared there during the run"
            raise _refuse(plan.option, target, f"{why}; the new output was not kept")
        old = Path(tempfile.mkdtemp(prefix=f"{_OLD_PREFIX}{os.getpid()}-", dir=target.parent))
        os.replace(target, old)
        try:
            os.replace(tmp, target)
        except BaseException:
            os.replace(old, target)
            raise
        _mark(old)
        shutil.rmtree(old, ignore_errors=True)
        return
    os.replace(tmp, target)


def config_toml(config: EngineConfig) -> str:
    """The fully resolved configuration as TOML, which :func:`rotcyl.load_config` reads back.

    Every value is written and no ``preset`` line, so the file reproduces the run whatever
    the shipped presets become.
    """
    head = "# The resolved configuration of this run, written by rotcyl"
    if config.preset:
        head += f" (from preset {config.preset!r}, with every value resolved)"
    return head + ".\n" + to_toml(config, with_preset=False)


def write_config_toml(folder: Path, config: EngineConfig) -> None:
    """Write :data:`CONFIG_NAME` into ``folder`` atomically."""
    write_text_atomic(folder / CONFIG_NAME, config_toml(config))
