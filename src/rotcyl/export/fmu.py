"""Export an engine as an FMI 2.0 co-simulation FMU (through pythonfmu).

::

    fmu = export_fmu(rotcyl.preset("shop-air"), "engine.fmu")
    fmu.to_pandas()        # its inputs, outputs and parameters with units
    fmpy.simulate_fmu("engine.fmu", stop_time=1.0, output_interval=1e-3, input=...)

The FMU holds the resolved config and a one-line script; the engine itself runs in the
installed rotcyl (:mod:`rotcyl.export.fmu_slave`), so running it needs a Python with
rotcyl (and pythonfmu's loader finds that Python's shared library): ``docs/export.md``.

Longer than 400 lines: the model description (variables, units, causality) and the
export with its checks are one document, read together.

Variables, by FMI causality:

* inputs: ``load.output2_torque`` [N m], the torque resisting output 2, and with an air
  drive its supply pressure [Pa] (``pneumatics.supply_pressure``, or with a ``[tank]`` the
  regulator's set pressure ``tank.regulator_pressure``), each held over a step;
* outputs: columns of the run at the communication points (default
  :func:`default_outputs`; any column of the model's run by ``outputs=``) and
  ``air_mass_flow`` = mdot_supply1 + mdot_supply2 [kg/s];
* parameters: every finite numeric config key but the inputs and the run's own time grid
  (``simulation.t_end``, ``output_dt``, ``max_samples``: the master's stop time and
  communication step stand for them); ``initial.*`` are fixed (read at initialisation),
  the others tunable (a change acts from the next step, from the current state).
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import stat
import sys
import tempfile
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.columns import column_info
from rotcyl.config.sections import EngineConfig
from rotcyl.config.text import PATH_LIMIT, quote
from rotcyl.errors import ConfigError, OutputError
from rotcyl.extras import require

if TYPE_CHECKING:  # pragma: no cover
    import pandas

#: Class name of the slave in the FMU: its FMI model identifier.
MODEL_IDENTIFIER = "RotcylEngine"
#: The FMU's script: the slave class, all of whose code is in the installed rotcyl.
SCRIPT = f'''"""rotcyl engine FMU: the slave is rotcyl.export.fmu_slave.EngineSlave (rotcyl installed)."""

from rotcyl.export.fmu_slave import EngineSlave, hold_globals

hold_globals(globals())


class {MODEL_IDENTIFIER}(EngineSlave):
    """The engine of resources/rotcyl_fmu.json."""
'''
#: Keys that set a native run's time grid, replaced by the master's in co-simulation.
TIME_GRID_KEYS = ("simulation.t_end", "simulation.output_dt", "simulation.max_samples")


@dataclass(frozen=True)
class FmuVariable:
    """One variable of the FMU.

    Attributes
    ----------
    name : str
        FMI name: a config key (inputs, parameters) or a column (outputs).
    causality : str
        ``"input"``, ``"output"`` or ``"parameter"``.
    unit : str
        SI unit (``"-"`` for a ratio).
    start : float or None
        Start value (the config's, or the output's at t = 0).
    variability : str
        ``"continuous"``, ``"tunable"`` or ``"fixed"``.
    description : str
        One line.
    integer : bool
        An Integer variable (a count), else Real.
    """

    name: str
    causality: str
    unit: str
    start: float | None
    variability: str
    description: str = ""
    integer: bool = False

    def to_spec(self) -> dict[str, Any]:
        """The entry of the FMU's ``rotcyl_fmu.json``."""
        return {
            "name": self.name,
            "unit": self.unit,
            "start": self.start,
            "variability": self.variability,
            "description": self.description,
            "integer": self.integer,
        }


@dataclass(frozen=True)
class FmuExport:
    """An FMU written by :func:`export_fmu`.

    Attributes
    ----------
    path : Path
        The ``.fmu`` file, absolute.
    model_identifier : str
        FMI model identifier (the slave's class name).
    model : str
        The rotcyl model the FMU runs (``rigid``, ``rigid-pneumatic``, ...).
    variables : tuple of FmuVariable
        Inputs, then outputs, then parameters.
    config : EngineConfig
        The exported config (the parameters' start values).
    """

    path: Path
    model_identifier: str
    model: str
    variables: tuple[FmuVariable, ...]
    config: EngineConfig = field(repr=False)

    def of(self, causality: str) -> tuple[FmuVariable, ...]:
        """The variables of one causality (``"input"``, ``"output"``, ``"parameter"``)."""
        return tuple(v for v in self.variables if v.causality == causality)

    @property
    def summary(self) -> dict[str, Any]:
        """The FMU's facts as a JSON-ready dict."""
        from rotcyl.output.writers import version

        return {
            "path": str(self.path),
            "fmi_version": "2.0",
            "fmi_type": "CoSimulation",
            "model_identifier": self.model_identifier,
            "model": self.model,
            "rotcyl_version": version(),
            "runtime": "a Python with rotcyl installed (pythonfmu loads it)",
            "inputs": [v.to_spec() for v in self.of("input")],
            "outputs": [v.to_spec() for v in self.of("output")],
            "parameters": [v.to_spec() for v in self.of("parameter")],
        }

    @property
    def message(self) -> str:
        """One line: what was written."""
        n_in, n_out, n_par = (len(self.of(c)) for c in ("input", "output", "parameter"))
        return (
            f"FMU {self.model_identifier} ({self.model}, FMI 2.0 co-simulation) written to "
            f"{self.path}: {n_in} inputs, {n_out} outputs, {n_par} parameters; it runs in a "
            "Python with rotcyl installed"
        )

    def to_pandas(self) -> pandas.DataFrame:
        """One row per variable: causality, unit, start, variability, description."""
        import pandas as pd

        rows = [
            {
                "name": v.name,
                "causality": v.causality,
                "unit": v.unit,
                "start": v.start,
                "variability": v.variability,
                "description": v.description,
            }
            for v in self.variables
        ]
        return pd.DataFrame(rows).set_index("name")


def supply_key(config: EngineConfig) -> str | None:
    """The config key of the supply-pressure input: None without an air drive."""
    if config.pneumatics is None:
        return None
    return "tank.regulator_pressure" if config.tank is not None else "pneumatics.supply_pressure"


def default_outputs(config: EngineConfig) -> tuple[str, ...]:
    """The outputs an FMU of ``config`` has unless told otherwise."""
    names = [
        "phi_block",
        "omega_block",
        "omega_out1",
        "omega_out2",
        "torque_out1_shaft",
        "torque_out2_shaft",
    ]
    if config.pneumatics is not None:
        names += ["air_mass_flow", "mass_supply", "p_supply", "torque_pneumatic"]
    if config.tank is not None:
        names += ["p_tank", "m_tank"]
    return tuple(names)


def _inputs(config: EngineConfig) -> list[FmuVariable]:
    out = [
        FmuVariable(
            "load.output2_torque",
            "input",
            "N m",
            float(config.load.output2_torque),
            "continuous",
            "torque resisting output 2 (the load)",
        )
    ]
    key = supply_key(config)
    if key is not None:
        section, _, name = key.partition(".")
        what = "regulator set pressure (absolute)" if config.tank else "supply pressure (absolute)"
        out.append(
            FmuVariable(
                key,
                "input",
                "Pa",
                float(getattr(getattr(config, section), name)),
                "continuous",
                what,
            )
        )
    return out


def _outputs(names: Sequence[str], sample: dict[str, float]) -> list[FmuVariable]:
    from rotcyl.export.fmu_slave import DERIVED_OUTPUTS

    out = []
    seen: set[str] = set()
    for name in names:
        if name in seen:
            continue
        seen.add(name)
        if name in DERIVED_OUTPUTS:
            columns, unit, text = DERIVED_OUTPUTS[name]
            start = sum(sample[c] for c in columns) if all(c in sample for c in columns) else None
        else:
            info = column_info(name)
            start = sample.get(name)
            unit, text = (info.unit, info.meaning) if info is not None else ("", "")
        if start is None:
            allowed = ", ".join([*sorted(sample), *DERIVED_OUTPUTS])
            raise ConfigError(
                f"outputs entry {name!r} is not a column of this model's run: allowed are {allowed}"
            )
        out.append(FmuVariable(name, "output", unit, float(start), "continuous", text))
    return out


def _parameters(config: EngineConfig, inputs: Sequence[FmuVariable]) -> list[FmuVariable]:
    from rotcyl.export.keys import numeric_keys

    taken = {v.name for v in inputs} | set(TIME_GRID_KEYS)
    return [
        FmuVariable(
            k.name,
            "parameter",
            k.unit,
            k.value,
            "fixed" if k.name.startswith("initial.") else "tunable",
            k.description,
            k.integer,
        )
        for k in numeric_keys(config)
        if k.name not in taken
    ]


def _written_by_rotcyl(path: Path) -> bool:
    """Whether ``path`` is an FMU this package wrote (its spec inside)."""
    from rotcyl.export.fmu_slave import SPEC_NAME

    try:
        with zipfile.ZipFile(path) as zf:
            return f"resources/{SPEC_NAME}" in zf.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def _check_target(path: Path, overwrite: bool) -> None:
    shown = quote(str(path), PATH_LIMIT)
    if path.suffix != ".fmu":
        raise OutputError(f"path {shown} is invalid: allowed is a file name ending in .fmu")
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return
    except OSError as exc:
        raise OutputError(f"path {shown} cannot be written: {exc.strerror or exc}") from None
    if stat.S_ISDIR(mode):
        raise OutputError(f"path {shown} is a folder: allowed is a file name ending in .fmu")
    if not stat.S_ISREG(mode):  # a pipe would block the check below; a device is no FMU
        raise OutputError(
            f"path {shown} is not a regular file: allowed is a new file, or an earlier rotcyl "
            "FMU with overwrite"
        )
    if not _written_by_rotcyl(path):
        raise OutputError(
            f"path {shown} exists and is not an FMU rotcyl wrote: allowed is a new "
            "file, or an earlier rotcyl FMU with overwrite"
        )
    if not overwrite:
        raise OutputError(
            f"path {shown} exists (an earlier rotcyl FMU): allowed is a new file, or "
            "overwrite=True to replace it"
        )


def _missing_parents(path: Path) -> list[Path]:
    """The folders above ``path`` that do not exist yet, nearest first."""
    missing = []
    for parent in path.parents:
        if parent.exists():
            break
        missing.append(parent)
    return missing


def export_fmu(
    config: EngineConfig,
    path: str | os.PathLike[str],
    *,
    outputs: Sequence[str] | None = None,
    overwrite: bool = False,
) -> FmuExport:
    """Write ``config``'s engine as an FMI 2.0 co-simulation FMU.

    Parameters
    ----------
    config : EngineConfig
        The rigid engine, or the compressed-air engine on the rigid or elastic mechanism
        (with or without a tank).
    path : str or path-like
        The ``.fmu`` file to write (new, or an earlier rotcyl FMU with ``overwrite``).
    outputs : sequence of str, optional
        Columns of the run to expose (default :func:`default_outputs`).
    overwrite : bool
        Replace an earlier FMU that rotcyl wrote at ``path``.

    Returns
    -------
    FmuExport
        The file and its variables.

    Raises
    ------
    ConfigError
        A model that cannot be exported (the elastic model without air, the multibody
        models: their state cannot be continued step by step), or an unknown output.
    OutputError
        A path that may not be written.
    MissingExtraError
        pythonfmu is not installed (``pip install 'rotcyl[fmu]'``); an ImportError and a
        ConfigError.

    Examples
    --------
    >>> import pathlib, tempfile, rotcyl
    >>> folder = tempfile.TemporaryDirectory()
    >>> fmu = rotcyl.export_fmu(rotcyl.preset("paper"), pathlib.Path(folder.name) / "e.fmu")
    >>> [v.name for v in fmu.of("input")]
    ['load.output2_torque']
    >>> fmu.to_pandas().loc["omega_block", "unit"]
    'rad/s'
    >>> folder.cleanup()
    """
    from rotcyl.export.stepper import Stepper, require_steppable

    require_steppable(config, "export_fmu()")
    FmuBuilder = require("fmu").FmuBuilder
    from rotcyl.export.fmu_slave import SPEC_FORMAT
    from rotcyl.output.writers import version

    target = Path(path).absolute()
    _check_target(target, overwrite)
    stepper = Stepper(config, on_stall="hold")
    inputs = _inputs(config)
    variables = (
        *inputs,
        *_outputs(default_outputs(config) if outputs is None else outputs, stepper.sample()),
        *_parameters(config, inputs),
    )
    spec = {
        "format": SPEC_FORMAT,
        "rotcyl_version": version(),
        "description": f"rotcyl {stepper.model} engine (compressed-air engine with rotating cylinders)",
        "model": stepper.model,
        "config": config.to_dict(),
        "inputs": [v.to_spec() for v in variables if v.causality == "input"],
        "outputs": [v.to_spec() for v in variables if v.causality == "output"],
        "parameters": [v.to_spec() for v in variables if v.causality == "parameter"],
    }
    created = _missing_parents(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _build(target, spec, FmuBuilder)
    except OSError as exc:  # a full disk, a read-only folder: nothing is left
        for folder in created:
            with contextlib.suppress(OSError):
                folder.rmdir()
        if isinstance(exc, OutputError):
            raise
        raise OutputError(
            f"path {quote(str(target), PATH_LIMIT)} cannot be written: {exc.strerror or exc}"
        ) from None
    return FmuExport(
        path=target,
        model_identifier=MODEL_IDENTIFIER,
        model=stepper.model,
        variables=tuple(variables),
        config=config,
    )


def _build(target: Path, spec: dict[str, Any], builder: Any) -> None:
    """Build the FMU of ``spec`` in a temporary folder beside ``target``, then move it there."""
    from rotcyl.export.fmu_slave import SPEC_NAME
    from rotcyl.output.writers import version

    with tempfile.TemporaryDirectory(prefix=".rotcyl-fmu-", dir=target.parent) as tmp:
        folder = Path(tmp)
        script = folder / "rotcyl_engine_fmu.py"
        script.write_text(SCRIPT, encoding="utf-8")
        (folder / SPEC_NAME).write_text(json.dumps(spec, indent=1) + "\n", encoding="utf-8")
        # `pythonfmu deploy -f engine.fmu` installs what this lists into the running Python
        (folder / "requirements.txt").write_text(f"rotcyl=={version()}\n", encoding="utf-8")
        built = folder / target.name
        path_before = list(sys.path)
        # the builder imports the script by its name: never an earlier export's module
        sys.modules.pop(script.stem, None)
        importlib.invalidate_caches()
        try:
            builder.build_FMU(
                script,
                dest=built,
                project_files=[folder / SPEC_NAME, folder / "requirements.txt"],
                needsExecutionTool="true",
            )
        finally:
            sys.path[:] = path_before  # the builder leaves its script folder on sys.path
            sys.modules.pop(script.stem, None)
        os.replace(built, target)
