"""The FMI 2.0 co-simulation slave of an exported engine (run inside the FMU by pythonfmu).

The FMU's script holds one line, a subclass of :class:`EngineSlave`; everything it does is
here, in the installed rotcyl, and the FMU's ``resources/rotcyl_fmu.json`` (written by
:func:`rotcyl.export.fmu.export_fmu`) says which engine: the resolved config, the inputs,
outputs and parameters with their units.

Life of an instance (FMI 2.0 co-simulation):

1. instantiated: the spec is read, the variables registered, the engine built from the
   config, the outputs set to its state at t = 0 (so their ``initial="exact"`` start
   values are true);
2. parameters and inputs set by the master; ``exitInitializationMode`` builds the run
   from the config with those values (``initial.*`` are read here, and only here);
3. each ``doStep(t, h)`` integrates the engine from its state at t to t + h with the
   inputs and parameters held at their current values
   (:class:`rotcyl.export.stepper.Stepper`, ``on_stall="hold"``) and sets the outputs to
   the state at t + h. A tunable parameter changed between steps acts from the next
   step on, from the current state.

Errors (a value out of range, a failed integration, a step that does not start where the
last one ended) are logged to the master on one line and the step returns fmi2Error.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

#: The spec file inside the FMU's resources.
SPEC_NAME = "rotcyl_fmu.json"
#: Version of the spec's layout.
SPEC_FORMAT = 1
#: Derived outputs: name -> (columns summed, unit, description).
DERIVED_OUTPUTS: dict[str, tuple[tuple[str, ...], str, str]] = {
    "air_mass_flow": (
        ("mdot_supply1", "mdot_supply2"),
        "kg/s",
        "air flow through both supply ports into the chambers",
    ),
}
#: How far a step's start may lie from where the last one ended, relative to the step [-].
TIME_TOLERANCE = 1e-9


class _UnitReal(Real):
    """A Real variable with its SI ``unit`` (declared in the model's UnitDefinitions)."""

    def __init__(self, name: str, unit: str = "", **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.unit = unit if unit not in ("", "-") else ""

    def to_xml(self) -> Element:
        node = super().to_xml()
        if self.unit:
            node.find("Real").set("unit", self.unit)  # type: ignore[union-attr]
        return node


#: The globals of every execution of an FMU's script, held for the life of the process.
#: pythonfmu 0.7's loader (``PySlaveInstance.cpp``, ``findClass``) releases the reference
#: ``PyModule_GetDict`` only lends it, once at every fmi2Instantiate: without one reference
#: more, the script's module dict is freed while its functions still use it, and the next
#: garbage collection reads freed memory (a segmentation fault after the run, about one in
#: two). The script runs once on import and once more at every fmi2Instantiate, so holding
#: its globals at each run gives the dict at least the references it really has.
_HELD_GLOBALS: list[dict[str, Any]] = []


def hold_globals(namespace: dict[str, Any]) -> None:
    """Hold one more reference to an FMU script's ``namespace`` (see :data:`_HELD_GLOBALS`)."""
    _HELD_GLOBALS.append(namespace)


class EngineSlave(Fmi2Slave):
    """The rotcyl engine as an FMI 2.0 co-simulation slave (see the module docstring)."""

    author = "rotcyl"
    license = "MIT"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        from rotcyl.config.parameters import build_config
        from rotcyl.output.writers import version

        resources = Path(self.resources or ".")
        spec = json.loads((resources / SPEC_NAME).read_text(encoding="utf-8"))
        if spec.get("format") != SPEC_FORMAT:
            raise RuntimeError(
                f"{SPEC_NAME} has format {spec.get('format')!r}: this rotcyl reads {SPEC_FORMAT}"
            )
        self._spec = spec
        self.description = spec.get("description")
        self.version = spec.get("rotcyl_version")
        if spec.get("rotcyl_version") != version():
            self.log(
                f"exported by rotcyl {spec.get('rotcyl_version')}, running on {version()}",
                status=Fmi2Status.warning,
            )
        self._base = build_config(spec["config"])
        self._values: dict[str, float] = {}
        self._outputs: dict[str, float] = {}
        for item in spec["inputs"]:
            self._values[item["name"]] = float(item["start"])
        for item in spec["parameters"]:
            self._values[item["name"]] = float(item["start"])
        self._stepper: Any = None
        self._applied: dict[str, float] | None = None
        self._start(self._base)
        for item in spec["inputs"]:
            self._register(item, Fmi2Causality.input, Fmi2Variability.continuous, None)
        for item in spec["outputs"]:
            self._register(
                item, Fmi2Causality.output, Fmi2Variability.continuous, Fmi2Initial.exact
            )
        for item in spec["parameters"]:
            variability = (
                Fmi2Variability.fixed if item["variability"] == "fixed" else Fmi2Variability.tunable
            )
            self._register(item, Fmi2Causality.parameter, variability, Fmi2Initial.exact)

    # ------------------------------------------------------------------ variables

    def _register(
        self, item: dict[str, Any], causality: Any, variability: Any, initial: Any
    ) -> None:
        name = item["name"]
        store = self._outputs if causality == Fmi2Causality.output else self._values
        common = dict(
            causality=causality,
            variability=variability,
            initial=initial,
            description=item.get("description") or None,
            getter=lambda: store[name],
            setter=None
            if causality == Fmi2Causality.output
            else (lambda v: store.__setitem__(name, float(v))),
        )
        if item.get("integer"):
            var: Any = Integer(name, **common)
        else:
            var = _UnitReal(name, unit=item.get("unit", ""), **common)
        self.register_variable(var, nested=False)

    def to_xml(self, model_options: dict[str, str] | None = None) -> Element:
        """The model description, with the SI units of the variables declared."""
        root = super().to_xml(model_options or {})
        units = sorted(
            {
                str(item.get("unit"))
                for group in ("inputs", "outputs", "parameters")
                for item in self._spec[group]
                if item.get("unit") not in (None, "", "-") and not item.get("integer")
            }
        )
        if units:
            definitions = Element("UnitDefinitions")
            for unit in units:
                SubElement(definitions, "Unit", attrib={"name": unit})
            position = [child.tag for child in root].index("CoSimulation") + 1
            root.insert(position, definitions)
        return root

    # ------------------------------------------------------------------ the run

    def _config(self) -> Any:
        """The base config with the current inputs and parameters."""
        changed = {
            key: (int(round(v)) if key in self._integers() else v)
            for key, v in self._values.items()
            if v != self._start_values()[key]
        }
        return self._base.with_values(changed) if changed else self._base

    def _integers(self) -> set[str]:
        return {i["name"] for i in self._spec["parameters"] if i.get("integer")}

    def _start_values(self) -> dict[str, float]:
        return {
            i["name"]: float(i["start"]) for g in ("inputs", "parameters") for i in self._spec[g]
        }

    def _start(self, config: Any) -> None:
        from rotcyl.export.stepper import Stepper

        self._stepper = Stepper(config, on_stall="hold")
        self._applied = dict(self._values)
        self._set_outputs(self._stepper.sample())

    def _set_outputs(self, row: dict[str, float]) -> None:
        for item in self._spec["outputs"]:
            name = item["name"]
            if name in DERIVED_OUTPUTS:
                self._outputs[name] = float(sum(row[c] for c in DERIVED_OUTPUTS[name][0]))
            else:
                self._outputs[name] = float(row[name])

    def exit_initialization_mode(self) -> None:
        """Build the run from the config with the values the master set."""
        if self._values != self._applied:
            self._start(self._config())

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Integrate from ``current_time`` to ``current_time + step_size`` [s]."""
        from rotcyl.errors import ConfigError, SolverError

        stepper = self._stepper
        try:
            if abs(current_time - stepper.t) > TIME_TOLERANCE * max(step_size, 1e-300) + 1e-12:
                raise ConfigError(
                    f"doStep at t = {current_time!r} s, but the engine is at t = {stepper.t!r} s: "
                    "allowed are steps that start where the last one ended"
                )
            if self._values != self._applied:
                stepper.set_config(self._config())
                self._applied = dict(self._values)
            columns = stepper.advance(current_time + step_size)
            self._set_outputs({k: float(v[-1]) for k, v in columns.items()})
        except (ConfigError, SolverError, ValueError) as exc:
            self.log(f"rotcyl: {exc}", status=Fmi2Status.error)
            return False
        return True

    def spec(self) -> dict[str, Any]:
        """The FMU's spec (a copy)."""
        return json.loads(json.dumps(self._spec))
