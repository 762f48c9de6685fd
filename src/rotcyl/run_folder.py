"""Read an output folder back: the run of ``rotcyl simulate`` or the modes of ``rotcyl modes``.

The folder must be an untouched rotcyl output (its manifest lists every file with an
unchanged hash, :func:`rotcyl.output.folder.rotcyl_output_defect`) holding
``config.toml`` and either ``timeseries.csv`` (a run) or ``modes.json`` (the modes).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from rotcyl.config.parameters import EngineConfig, load_config
from rotcyl.config.text import PATH_LIMIT, quote
from rotcyl.errors import ConfigError
from rotcyl.output.folder import CONFIG_NAME, rotcyl_output_defect
from rotcyl.output.writers import read_timeseries
from rotcyl.results import SimulationResult


def read_output_folder(
    folder: str | os.PathLike[str], option: str = "folder"
) -> tuple[EngineConfig, SimulationResult | None, dict[str, Any] | None]:
    """The config and the run (``timeseries.csv``) or the modes document of ``folder``.

    Returns
    -------
    (EngineConfig, SimulationResult or None, dict or None)
        The resolved config, and the run or (a modes folder) the ``modes.json`` document.

    Raises
    ------
    ConfigError
        A folder that is not a rotcyl output with a run or modes in it (one line).
    """
    path = Path(folder)
    text = os.fspath(folder)
    defect = rotcyl_output_defect(path)
    if defect is not None:
        raise ConfigError(f"{option} {quote(text, PATH_LIMIT)} is invalid: {defect}")
    if not (path / CONFIG_NAME).is_file():
        raise ConfigError(f"{option} {quote(text, PATH_LIMIT)} is invalid: it has no {CONFIG_NAME}")
    config = load_config(path / CONFIG_NAME)
    if (path / "timeseries.csv").is_file():
        columns = read_timeseries(path / "timeseries.csv")
        model = "run"
        summary = path / "summary.json"
        if summary.is_file():
            model = str(json.loads(summary.read_text(encoding="utf-8")).get("model", model))
        t = np.asarray(columns.pop("t"), dtype=float)
        result = SimulationResult(model=model, config=config, t=t, columns={"t": t, **columns})
        return config, result, None
    if (path / "modes.json").is_file():
        return config, None, json.loads((path / "modes.json").read_text(encoding="utf-8"))
    raise ConfigError(
        f"{option} {quote(text, PATH_LIMIT)} is invalid: allowed is the folder of 'rotcyl simulate' "
        "(timeseries.csv) or of 'rotcyl modes' (modes.json)"
    )
