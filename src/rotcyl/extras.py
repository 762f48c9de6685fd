"""The optional dependencies (extras) and the one-line hint when one is missing.

The base install (``pip install rotcyl``) runs the rigid and elastic models, the
compressed-air drive and every study built on them. The rest comes with an extra:

=========  ==========================================  ===================================
extra      brings                                      for
=========  ==========================================  ===================================
``mbs``    Exudyn                                      ``simulation.model = "mbs"``,
                                                       ``"mbs-compliant"``, ``compare``,
                                                       ``paper``
``app``    Dash, plotly                                ``rotcyl app``
``dask``   distributed                                 ``sweep --scheduler``
``video``  imageio-ffmpeg                              ``animate --out FILE.mp4``
``fmu``    pythonfmu, fmpy                             ``export_fmu``, ``rotcyl fmu``
``netcdf`` xarray, h5netcdf                            a ``.nc`` time series
``docs``   mkdocs-material, mkdocstrings, nbclient     ``make docs``
``all``    every extra above and the export extras
=========  ==========================================  ===================================

:func:`require` is called where a package's use begins (``rotcyl.mbs``, ``rotcyl.app``,
...); it raises :class:`rotcyl.errors.MissingExtraError` naming the feature and the
``pip install`` to run, which the command line prints as one line (exit code 2).
"""

from __future__ import annotations

import importlib
from types import ModuleType

from rotcyl.errors import MissingExtraError

#: ``{extra: (module imported, what needs it)}`` of the extras with a hint.
EXTRAS: dict[str, tuple[str, str]] = {
    "mbs": ("exudyn", "the multibody model (simulation.model = 'mbs' or 'mbs-compliant')"),
    "app": ("dash", "the interactive page (rotcyl app)"),
    "dask": ("distributed", "a sweep on a Dask scheduler"),
    "video": ("imageio_ffmpeg", "an .mp4 animation"),
    "fmu": ("pythonfmu", "an FMU export (export_fmu, rotcyl fmu)"),
    "netcdf": ("xarray", "a netCDF file (format 'netcdf')"),
}


def install_hint(extra: str) -> str:
    """The command that installs ``extra``: ``pip install 'rotcyl[mbs]'``."""
    return f"pip install 'rotcyl[{extra}]'"


def require(extra: str, module: str | None = None, feature: str | None = None) -> ModuleType:
    """Import the module of ``extra``, or raise the one-line hint.

    Parameters
    ----------
    extra : str
        A key of :data:`EXTRAS` (or another extra, with ``module`` and ``feature``).
    module : str, optional
        The module to import (default: the extra's).
    feature : str, optional
        What needs it, for the message (default: the extra's).

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    MissingExtraError
        ``the multibody model (...) needs exudyn, which is not installed: pip install
        'rotcyl[mbs]'``.

    Examples
    --------
    >>> from rotcyl.extras import require
    >>> require("mbs").__name__
    'exudyn'
    """
    default_module, default_feature = EXTRAS.get(extra, (extra, extra))
    name = module or default_module
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        if exc.name is not None and name != exc.name and not name.startswith(f"{exc.name}."):
            raise  # the package is there but one of its own imports failed: not ours to hide
        raise MissingExtraError(
            f"{feature or default_feature} needs {name.split('.')[0]}, which is not "
            f"installed: {install_hint(extra)}",
            extra,
        ) from None


__all__ = ["EXTRAS", "install_hint", "require"]
