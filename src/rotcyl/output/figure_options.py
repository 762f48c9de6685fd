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
from collections.abc import Iterator
from pathlib import Path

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

        if style not in matplotlib.style.available and not Path(style).is_file():
            shown = ", ".join(sorted(matplotlib.style.available)[:8])
            raise ConfigError(
                f"style = {style!r} is invalid: allowed are 'default', a Matplotlib style "
                f"({shown}, ...: matplotlib.style.available) or a .mplstyle file"
            )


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
