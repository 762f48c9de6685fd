"""Export to other tools: a run with values stepped in time, an FMU, a state-space model.

``simulate_steps``  one run whose config values change at given times
``export_fmu``      the engine as an FMI 2.0 co-simulation FMU (``docs/export.md``)
``linearise``       A, B, C, D about steady rotation, named states, inputs and outputs
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.config.sections import EngineConfig
from rotcyl.config.system import refuse_system
from rotcyl.results import Run

if TYPE_CHECKING:  # pragma: no cover - the export modules are imported when called
    from rotcyl.export.fmu import FmuExport
    from rotcyl.export.state_space import Linearisation

def simulate_steps(
    config: EngineConfig, steps: Sequence[tuple[float, Mapping[str, Any]]]
) -> Run:
    """One run whose config values change at given times (a load step, a pressure step).

    ``steps`` is ``[(time [s], {"section.key": value}), ...]``: from each time on, the run
    goes on from the state it reached under the changed values
    (:func:`rotcyl.export.steps.simulate_steps`, which documents the rules).

    Examples
    --------
    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=0.2"])
    >>> run = rotcyl.simulate_steps(cfg, [(0.1, {"load.output2_torque": 1.0})])
    >>> bool(run["omega_block"][-1] < run["omega_block"][100])
    True
    """
    from rotcyl.export.steps import simulate_steps as _simulate_steps

    refuse_system(config, "simulate_steps()")

    return _simulate_steps(config, steps)


def export_fmu(
    config: EngineConfig,
    path: str | Path,
    *,
    outputs: Sequence[str] | None = None,
    overwrite: bool = False,
) -> FmuExport:
    """The engine as an FMI 2.0 co-simulation FMU (pythonfmu; ``docs/export.md``).

    Inputs ``load.output2_torque`` [N m] and, with an air drive, the supply pressure [Pa];
    outputs the speeds, shaft torques and air flow; every numeric config key a parameter.
    The FMU runs in a Python with rotcyl installed. See
    :func:`rotcyl.export.fmu.export_fmu`.

    Raises
    ------
    ConfigError
        A model that cannot be exported (elastic without air, multibody), a bad output.
    OutputError
        A path that may not be written.

    Examples
    --------
    >>> import pathlib, tempfile, rotcyl
    >>> folder = tempfile.TemporaryDirectory()
    >>> fmu = rotcyl.export_fmu(rotcyl.preset("paper"), pathlib.Path(folder.name) / "e.fmu")
    >>> fmu.model_identifier, [v.name for v in fmu.of("input")]
    ('RotcylEngine', ['load.output2_torque'])
    >>> folder.cleanup()
    """
    from rotcyl.export.fmu import export_fmu as _export_fmu

    refuse_system(config, "export_fmu()")

    return _export_fmu(config, path, outputs=outputs, overwrite=overwrite)


def linearise(config: EngineConfig, speed: float | None = None) -> Linearisation:
    """The state-space model A, B, C, D about steady rotation at ``speed`` [rad/s].

    States (block speed, spring deflections and rates), inputs (the ``[load]`` torques)
    and outputs (speeds, shaft torques) are named; ``.system`` is a python-control
    ``StateSpace`` when python-control is installed. See
    :func:`rotcyl.export.state_space.linearise`.

    Examples
    --------
    >>> import rotcyl
    >>> lin = rotcyl.linearise(rotcyl.preset("steel"), 50.0)
    >>> lin.inputs
    ('output1_torque', 'output2_torque', 'block_drive_torque')
    >>> round(float(max(abs(lin.eigenvalues.imag))) / 6.283185307179586)
    3469
    """
    from rotcyl.export.state_space import linearise as _linearise

    refuse_system(config, "linearise()")

    return _linearise(config, speed)
