"""How the figures a result writes are saved: file format, resolution and Matplotlib style.

Every figure rotcyl writes goes through :func:`rotcyl.output.plotting.save`. By default it
writes a PNG at 120 dpi in Matplotlib's default style. :func:`figure_options` changes that
for the figures saved inside a ``with`` block (``rotcyl ... --figure-format svg --dpi 200
--style ggplot`` on the command line)::

    import rotcyl
    with rotcyl.figure_options(format="svg", style="seaborn-v0_8-paper"):
        rotcyl.simulate(rotcyl.preset("paper")).save("results/paper-svg")

The options live in Matplotlib's ``rcParams`` inside ``matplotlib.rc_context`` and are
restored when the block ends, so nothing outlasts the call.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

from rotcyl.config.text import MAX_CONFIG_BYTES, PATH_LIMIT, quote, read_input_text
from rotcyl.errors import ConfigError

#: The formats a figure may be written in (``--figure-format``).
FORMATS = ("png", "svg", "pdf")
#: The resolution of a figure when none is asked for [dpi].
DEFAULT_DPI = 120
#: The range of ``dpi`` [dots per inch]: below 30 text is unreadable, above 1200 a figure
#: of a few inches runs to hundreds of megapixels.
DPI_RANGE = (30, 1200)
_RC_FORMAT = "savefig.format"
_RC_DPI = "savefig.dpi"


def check_figure_options(format: str = "png", dpi: int | None = None, style: str | None = None) -> None:  # noqa: A002
    """Refuse a format, resolution or style Matplotlib cannot use (one-line ConfigError).

    Parameters
    ----------
    format : {"png", "svg", "pdf"}
        File format of the figures.
    dpi : int, optional
        Resolution [dots per inch], 30 to 1200; default 120.
    style : str, optional
        A Matplotlib style name (``matplotlib.style.available``) or a ``.mplstyle`` file.
    """
    if format not in FORMATS:
        raise ConfigError(f"format = {format!r} is invalid: allowed are {', '.join(FORMATS)}")
    if dpi is not None and (isinstance(dpi, bool) or not DPI_RANGE[0] <= dpi <= DPI_RANGE[1]):
        raise ConfigError(
            f"dpi = {dpi!r} is invalid: allowed is an integer {DPI_RANGE[0]} <= dpi <= {DPI_RANGE[1]}"
        )
    if style is not None and style != "default":
        import matplotlib.style

        if style in matplotlib.style.available:
            return
        shown = ", ".join(sorted(matplotlib.style.available)[:8])
        allowed = (
            f"allowed are 'default', a Matplotlib style ({shown}, ...: "
            "matplotlib.style.available) or a .mplstyle file"
        )
        if not os.path.lexists(style):  # no such style nor file (a name too long is neither)
            raise ConfigError(f"style = {quote(style)} is invalid: {allowed}")
        # a file by the rules of every input file (a pipe would hang Matplotlib's reader)
        label = f"style {quote(style, PATH_LIMIT)}"
        read_input_text(style, label, MAX_CONFIG_BYTES, allowed)
        _check_style_file(style, label, allowed)


def _check_style_file(path: str, label: str, allowed: str) -> None:
    """Refuse a style file Matplotlib would read with warnings (a line without a colon, an
    unknown key, a bad value) or that sets nothing."""
    import warnings

    import matplotlib

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        params = matplotlib.rc_params_from_file(
            path, fail_on_error=False, use_default_template=False
        )
    if caught:
        why = str(caught[0].message).splitlines()[0] if str(caught[0].message) else "unreadable"
        raise ConfigError(f"{label} is not a Matplotlib style ({quote(why, 120)}): {allowed}")
    if not params:
        raise ConfigError(f"{label} sets no Matplotlib setting: {allowed}")


@contextlib.contextmanager
def figure_options(
    format: str = "png",  # noqa: A002 - the word Matplotlib uses
    dpi: int | None = None,
    style: str | None = None,
) -> Iterator[None]:
    """Inside the block, figures are saved as ``format`` at ``dpi`` in ``style``.

    Parameters
    ----------
    format : {"png", "svg", "pdf"}
        File format: a figure named ``x.png`` is written as ``x.svg`` or ``x.pdf``.
    dpi : int, optional
        Resolution [dots per inch] of raster output (and of the images inside a PDF or
        SVG), 30 to 1200; default 120.
    style : str, optional
        A Matplotlib style (``"ggplot"``, ``"seaborn-v0_8-paper"``, a ``.mplstyle`` file).

    Raises
    ------
    ConfigError
        An option outside the allowed values (checked before anything is drawn).

    Examples
    --------
    >>> from rotcyl.output.figure_options import figure_options, saved_format
    >>> with figure_options(format="svg", dpi=200):
    ...     saved_format()
    ('svg', 200)
    >>> saved_format()
    ('png', 120)
    """
    check_figure_options(format, dpi, style)
    import matplotlib
    import matplotlib.style

    with matplotlib.rc_context():
        if style is not None:
            matplotlib.style.use(style)
        matplotlib.rcParams[_RC_FORMAT] = format
        matplotlib.rcParams[_RC_DPI] = dpi if dpi is not None else DEFAULT_DPI
        yield


def saved_format() -> tuple[str, int]:
    """``(format, dpi)`` a figure is saved with now: PNG at 120 dpi outside
    :func:`figure_options` (Matplotlib's own ``savefig.dpi`` default is ``"figure"``)."""
    import matplotlib

    fmt = matplotlib.rcParams[_RC_FORMAT]
    dpi = matplotlib.rcParams[_RC_DPI]
    return (
        fmt if fmt in FORMATS else "png",
        int(dpi) if isinstance(dpi, int | float) and not isinstance(dpi, bool) else DEFAULT_DPI,
    )


def figure_path(path: Path) -> Path:
    """The file a figure meant for ``path`` (``x.png``) is written to in the current format."""
    fmt, _ = saved_format()
    return path.with_suffix(f".{fmt}") if path.suffix == ".png" else path


__all__ = ["DEFAULT_DPI", "FORMATS", "check_figure_options", "figure_options", "figure_path", "saved_format"]
