"""A run's time series in the formats of other tools: CSV, Parquet, netCDF, MATLAB ``.mat``.

::

    write_timeseries_as(path, result, "netcdf")     # timeseries.nc
    columns, units, attrs = read_timeseries_file(path)

=========  ===============  ==========================================================
format     file             what it holds besides the columns
=========  ===============  ==========================================================
csv        timeseries.csv   the header row (rotcyl's own file; units in rotcyl.json)
parquet    .parquet         units and meanings in the schema metadata (pandas, pyarrow)
netcdf     .nc              dimension ``t``; each variable's ``units`` and ``long_name``;
                            the resolved config as global attributes (each key as
                            ``section.key``, the whole as TOML in ``config_toml``)
mat        .mat             one column vector per column (valid MATLAB names), the
                            structs ``units`` and ``description`` by the same names,
                            ``names`` (MATLAB name -> column), ``rotcyl`` (version, model,
                            config_toml); scipy.io, MATLAB 5 format
=========  ===============  ==========================================================

Every value is the float64 of the run, so each format reads back to the same arrays;
units are those of the column registry (:mod:`rotcyl.columns`).
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.columns import column_info
from rotcyl.errors import ConfigError, MissingExtraError
from rotcyl.extras import EXTRAS, install_hint, require
from rotcyl.output.sampled import Sampled
from rotcyl.output.writers import version, write_timeseries

#: The formats and their file suffixes; csv is the default.
SUFFIXES = {"csv": ".csv", "parquet": ".parquet", "netcdf": ".nc", "mat": ".mat"}
FORMATS = tuple(SUFFIXES)
#: Longest MATLAB identifier (``namelengthmax``) [-].
MATLAB_NAME_MAX = 63


def check_format(format: str, what: str = "format") -> str:
    """``format`` if it is one of :data:`FORMATS`, else a one-line ConfigError naming ``what``."""
    if format not in SUFFIXES:
        raise ConfigError(
            f"{what} = {format!r} is invalid: allowed are " + ", ".join(repr(f) for f in FORMATS)
        )
    return format


def format_of(path: str | os.PathLike[str]) -> str:
    """The format a file name asks for by its suffix (``.nc`` netcdf, ...)."""
    suffix = Path(path).suffix.lower()
    for name, known in SUFFIXES.items():
        if suffix == known:
            return name
    raise ConfigError(
        f"path {str(path)!r} has no known suffix: allowed are "
        + ", ".join(SUFFIXES.values())
        + " (or give format=)"
    )


def timeseries_name(format: str) -> str:
    """The time-series file of a run folder in ``format`` (``timeseries.nc``, ...)."""
    return "timeseries" + SUFFIXES[check_format(format)]


def matlab_name(name: str) -> str:
    """A valid MATLAB identifier for a column name (letters, digits, _; a letter first)."""
    text = re.sub(r"\W", "_", name, flags=re.ASCII)
    if not text or not text[0].isalpha():
        text = "x" + text
    return text[:MATLAB_NAME_MAX]


def _columns(result: Sampled) -> dict[str, FloatArray]:
    from rotcyl.lazy_columns import LazyColumns

    names = result.column_names
    got = (
        result.columns.compute(names) if isinstance(result.columns, LazyColumns) else result.columns
    )
    return {n: np.asarray(got[n], dtype=np.float64) for n in names}


def _meta(result: Sampled) -> tuple[dict[str, str], dict[str, str], str]:
    from rotcyl.output.folder import config_toml

    units, meanings = {}, {}
    for name in result.column_names:
        info = column_info(name)
        units[name] = info.unit if info is not None else ""
        meanings[name] = info.meaning if info is not None else ""
    return units, meanings, config_toml(result.config)


def _config_attributes(result: Sampled) -> dict[str, Any]:
    """The resolved config as flat ``section.key`` attributes (numbers and text only)."""
    out: dict[str, Any] = {}
    for section, values in result.config.to_dict().items():
        if not isinstance(values, dict):
            if isinstance(values, str | int | float) and not isinstance(values, bool):
                out[f"config.{section}"] = values
            continue
        for key, value in values.items():
            if isinstance(value, bool):
                out[f"config.{section}.{key}"] = int(value)
            elif isinstance(value, int | float | str):
                out[f"config.{section}.{key}"] = value
            elif value is not None:
                out[f"config.{section}.{key}"] = json.dumps(value)
    return out


def _atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a temporary file in the same folder, then rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _netcdf_engine() -> str:
    import importlib.util

    for engine, modules in (("h5netcdf", ("h5netcdf", "h5py")), ("netcdf4", ("netCDF4",))):
        if all(importlib.util.find_spec(m) is not None for m in modules):
            return engine
    raise MissingExtraError(
        f"{EXTRAS['netcdf'][1]} needs h5netcdf or netCDF4, neither of which is installed: "
        f"{install_hint('netcdf')}",
        "netcdf",
    )


def _write_parquet(path: Path, result: Sampled) -> None:
    import pandas as pd

    units, meanings, toml = _meta(result)
    frame = pd.DataFrame(_columns(result))
    meta = {
        "rotcyl_version": version(),
        "model": result.model,
        "units": units,
        "meanings": meanings,
        "config_toml": toml,
    }
    frame.attrs["rotcyl"] = meta  # pandas keeps attrs in the parquet metadata
    _atomic(path, lambda tmp: frame.to_parquet(tmp, index=False))


def _write_netcdf(path: Path, result: Sampled) -> None:
    xr = require("netcdf")
    units, meanings, toml = _meta(result)
    columns = _columns(result)
    t = columns.pop("t")
    data = {
        name: ("t", values, {"units": units[name], "long_name": meanings[name]})
        for name, values in columns.items()
    }
    ds = xr.Dataset(
        data,
        coords={"t": ("t", t, {"units": units["t"], "long_name": meanings["t"]})},
        attrs={
            "title": f"rotcyl {result.model} run",
            "source": f"rotcyl {version()}",
            "model": result.model,
            "rotcyl_version": version(),
            "config_toml": toml,
            **_config_attributes(result),
        },
    )
    engine = _netcdf_engine()
    # built in memory, then written as plain bytes: HDF5 writing into a full disk itself
    # prints tracebacks from its finalisers and can crash the process at exit
    encoded = bytes(ds.to_netcdf(engine=engine))  # type: ignore[call-overload]
    _atomic(path, lambda tmp: tmp.write_bytes(encoded))


def _write_mat(path: Path, result: Sampled) -> None:
    from scipy.io import savemat

    units, meanings, toml = _meta(result)
    columns = _columns(result)
    names: dict[str, str] = {}
    data: dict[str, Any] = {}
    for name, values in columns.items():
        key = matlab_name(name)
        base, k = key, 2
        while key in names or key in ("units", "description", "names", "rotcyl"):
            key = f"{base[: MATLAB_NAME_MAX - len(str(k)) - 1]}_{k}"
            k += 1
        names[key] = name
        data[key] = values.reshape(-1, 1)
    data["units"] = {key: units[name] for key, name in names.items()}
    data["description"] = {key: meanings[name] for key, name in names.items()}
    data["names"] = dict(names)
    data["rotcyl"] = {"version": version(), "model": result.model, "config_toml": toml}

    def write(tmp: Path) -> None:
        savemat(tmp, data, long_field_names=True, do_compression=True, oned_as="column")

    _atomic(path, write)


def write_timeseries_as(
    path: str | os.PathLike[str], result: Sampled, format: str
) -> Path:
    """Write ``result``'s columns to ``path`` in ``format`` (atomically).

    ``csv`` is exactly :func:`rotcyl.results.write_timeseries` (the ``timeseries.csv`` of
    ``rotcyl simulate``, bit for bit).

    Raises
    ------
    ConfigError
        An unknown format (one line).
    MissingExtraError
        The format's optional library is missing (``pip install 'rotcyl[netcdf]'``); an
        ImportError and a ConfigError.
    """
    target = Path(path)
    writer = {
        "csv": write_timeseries,
        "parquet": _write_parquet,
        "netcdf": _write_netcdf,
        "mat": _write_mat,
    }[check_format(format)]
    writer(target, result)
    return target


def _text(value: Any) -> str:
    """A MATLAB char array read back (an empty one comes back as an empty array)."""
    if isinstance(value, np.ndarray):
        return "".join(map(str, value.ravel()))
    return str(value)


def read_timeseries_file(
    path: str | os.PathLike[str], format: str | None = None
) -> tuple[dict[str, FloatArray], dict[str, str], dict[str, Any]]:
    """Read a time series rotcyl wrote in any of its formats.

    Returns
    -------
    columns : dict of str to ndarray
        The columns by their rotcyl names (``t`` first).
    units : dict of str to str
        Their units as stored in the file (the registry's for a CSV).
    attributes : dict
        ``model``, ``rotcyl_version`` and ``config_toml`` where the format keeps them.
    """
    path = Path(path)
    fmt = check_format(format) if format is not None else format_of(path)
    if fmt == "csv":
        from rotcyl.output.writers import read_timeseries

        columns = read_timeseries(path)
        return columns, {n: (column_info(n).unit if column_info(n) else "") for n in columns}, {}
    if fmt == "parquet":
        import pandas as pd

        frame = pd.read_parquet(path)
        meta = frame.attrs.get("rotcyl", {})
        columns = {n: frame[n].to_numpy(dtype=np.float64) for n in frame.columns}
        return columns, dict(meta.get("units", {})), {k: v for k, v in meta.items() if k != "units"}
    if fmt == "netcdf":
        import xarray as xr

        with xr.open_dataset(path, engine=_netcdf_engine()) as ds:
            names = ["t", *ds.data_vars]
            columns = {n: np.asarray(ds[n].values, dtype=np.float64) for n in names}
            units = {n: str(ds[n].attrs.get("units", "")) for n in names}
            attrs = dict(ds.attrs)
        return columns, units, attrs
    from scipy.io import loadmat

    raw = loadmat(path, simplify_cells=True)
    names = raw["names"]
    columns = {names[k]: np.asarray(raw[k], dtype=np.float64).ravel() for k in names}
    units = {names[k]: _text(v) for k, v in raw["units"].items()}
    return columns, units, dict(raw["rotcyl"])


def export_run(
    result: Sampled,
    path: str | os.PathLike[str],
    format: str | None = None,
    overwrite: bool = False,
) -> Path:
    """``Run.export``: one time-series file at ``path`` (format from the suffix by default).

    Raises
    ------
    ConfigError
        An unknown format or suffix.
    OutputError
        ``path`` exists and ``overwrite`` is False, or it is a folder.
    """
    from rotcyl.errors import OutputError

    target = Path(path)
    fmt = check_format(format) if format is not None else format_of(target)
    if target.is_dir():
        raise OutputError(f"path {str(target)!r} is a folder: allowed is a file name")
    if target.exists() and not overwrite:
        raise OutputError(
            f"path {str(target)!r} exists: allowed is a new file, or overwrite=True to replace it"
        )
    return write_timeseries_as(target, result, fmt).absolute()
