"""Checks the front door's functions share: the config a study needs, and what its
progress bar counts."""

from __future__ import annotations

from rotcyl.config.sections import EngineConfig
from rotcyl.config.system import refuse_system
from rotcyl.errors import ConfigError

#: What a study's progress bar counts (a percentage of the work; a map counts its points).
PERCENT = 100.0


def require_drive(
    config: EngineConfig, study: str, tank: bool = False, steady: bool = False
) -> None:
    """Refuse a config a compressed-air study cannot honour (one line, naming the key).

    ``steady``: the study honours the loads of steady running (speed laws, a vehicle), not a
    time series or a controller (:func:`rotcyl.config.system.refuse_system`); otherwise it
    honours none of the system keys.
    """
    refuse_system(config, study, steady=steady)
    if config.pneumatics is None:
        raise ConfigError(
            f"{study} needs a [pneumatics] section: allowed is a compressed-air config "
            "(e.g. rotcyl.preset('shop-air'))"
        )
    if tank and config.tank is None:
        raise ConfigError(
            f"{study} needs a [tank] section: allowed is a config with [pneumatics] and "
            "[tank] (e.g. rotcyl.preset('pneumobil'))"
        )


def require_rigid(config: EngineConfig, study: str) -> None:
    if config.simulation.model != "rigid":
        raise ConfigError(
            f"simulation.model = {config.simulation.model!r} is invalid for {study}: allowed "
            "is 'rigid' (its cycle analysis runs on the rigid model; simulate() runs the "
            "drive on the elastic model)"
        )


def refuse_drive(config: EngineConfig, study: str) -> None:
    refuse_system(config, study)
    if config.pneumatics is not None:
        raise ConfigError(
            f"[pneumatics] is not supported by {study}: allowed is a config without "
            "[pneumatics] and [tank] (simulate() runs the compressed-air drive)"
        )
