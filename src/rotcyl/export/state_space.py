"""The engine linearised about steady rotation as a state-space model: A, B, C, D.

::

    lin = linearise(rotcyl.preset("steel"), speed=50.0)
    lin.A, lin.states          # z' = A z + B u,  y = C z + D u
    lin.system                 # a python-control StateSpace (named) when it is installed
    lin.save("results/ss50")   # state_space.json, state_space.csv, eigenvalues.csv, figure

The model is the elastic model's linearisation in deflection coordinates p = [phi, d...]
(:mod:`rotcyl.studies.modes`): M p'' + D p' + K p + E = 0 about phi' = Omega, the
deflections zero, with M, D, K averaged over one revolution (the mean-equivalent model of
the modes study; exact for a symmetric unit, e = 0, without gravity). The block angle is
cyclic (its K column averages to zero) and is left out, so the state is

    z = (phi', d_1 .. d_m, d_1' .. d_m')

named by the columns of the same quantities (``omega_block``, ``twist_out1_shaft``,
``twist_out2_shaft``, ``rod_deflection``, then ``twist_out1_rate``, ...), in the order of
the finite springs. A is :func:`rotcyl.studies.floquet.first_order_matrix` of the averaged
matrices, so its eigenvalues are the modes study's averaged ones (and the rigid-rate
root, -c/J for viscous damping c).

Inputs u are deviations of the loads of ``[load]`` [N m]: ``output1_torque`` and
``output2_torque`` (resisting their outputs) and ``block_drive_torque`` (driving the
block); B = -M^-1 dE/du, where E is linear in the loads. Outputs y are the
speeds ``omega_block``, ``omega_out1``, ``omega_out2`` [rad/s] and the shaft torques
``torque_out1_shaft``, ``torque_out2_shaft`` [N m] (``rod_force`` [N] with a rod
spring): the spring's torque -(k d + b d') on an elastic shaft, and on a rigid shaft the
torque that accelerates, damps and loads it, I theta'' + c theta' + T (so D is not zero).
Every quantity is a deviation from the steady motion at ``speed``; the config's loads
are the operating point, and ``holding_torque`` is the mean torque on the block that
steady rotation at ``speed`` would need from outside (0 when the config is in balance).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.output.writers import write_json, write_text_atomic
from rotcyl.results import Saveable

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

#: The load inputs, the keys of ``[load]`` (python-control names allow no dots) [N m].
INPUTS = ("output1_torque", "output2_torque", "block_drive_torque")
#: Deflection coordinate -> (state name, unit, rate name, rate unit).
_DEFLECTION_STATES = {
    "d1": ("twist_out1_shaft", "rad", "twist_out1_rate", "rad/s"),
    "d2": ("twist_out2_shaft", "rad", "twist_out2_rate", "rad/s"),
    "dr": ("rod_deflection", "m", "rod_deflection_rate", "m/s"),
}


@dataclass(frozen=True)
class Linearisation(Saveable):
    """The state-space model z' = A z + B u, y = C z + D u about steady rotation.

    Attributes
    ----------
    speed : float
        Block speed Omega of the steady motion [rad/s].
    A, B, C, D : ndarray
        The matrices [SI]: shapes (n, n), (n, 3), (p, n), (p, 3).
    states, inputs, outputs : tuple of str
        Names, in the order of the rows and columns.
    state_units, input_units, output_units : tuple of str
        Their SI units.
    holding_torque : float
        Mean external torque on the block that holds steady rotation at ``speed`` [N m].
    config : EngineConfig
        The linearised configuration.
    """

    speed: float
    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    state_units: tuple[str, ...]
    input_units: tuple[str, ...]
    output_units: tuple[str, ...]
    holding_torque: float
    config: EngineConfig = field(repr=False)

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A [1/s], by increasing magnitude."""
        lam = np.linalg.eigvals(self.A)
        return lam[np.lexsort((lam.imag, np.abs(lam)))]

    @property
    def system(self) -> Any:
        """A python-control ``StateSpace`` with the names, else the tuple (A, B, C, D)."""
        try:
            import control
        except ImportError:
            return (self.A.copy(), self.B.copy(), self.C.copy(), self.D.copy())
        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=list(self.states),
            inputs=list(self.inputs),
            outputs=list(self.outputs),
            name=f"rotcyl_{self.speed:g}_rad_s",
        )

    def frequency_response(
        self, omega: FloatArray, input_name: str = "output2_torque"
    ) -> FloatArray:
        """G(j w) = C (j w I - A)^-1 B + D from one input to every output, shape (p, len(w))."""
        j = self.inputs.index(input_name)
        n = self.A.shape[0]
        out = np.empty((len(self.outputs), len(omega)), dtype=complex)
        for k, w in enumerate(np.asarray(omega, dtype=float)):
            x = np.linalg.solve(1j * w * np.eye(n) - self.A, self.B[:, j])
            out[:, k] = self.C @ x + self.D[:, j]
        return out

    def to_pandas(self) -> pandas.DataFrame:
        """The block matrix [[A, B], [C, D]]: rows (state | output, name), columns
        (state | input, name)."""
        import pandas as pd

        top = np.hstack([self.A, self.B])
        bottom = np.hstack([self.C, self.D])
        # a state and an output may share a name (omega_block): the block is in the index
        rows = [("state", n) for n in self.states] + [("output", n) for n in self.outputs]
        cols = [("state", n) for n in self.states] + [("input", n) for n in self.inputs]
        frame = pd.DataFrame(
            np.vstack([top, bottom]),
            index=pd.MultiIndex.from_tuples(rows, names=["kind", "row"]),
            columns=pd.MultiIndex.from_tuples(cols, names=["kind", "column"]),
        )
        frame.attrs["units"] = dict(
            zip(
                [*self.states, *self.inputs, *self.outputs],
                [*self.state_units, *self.input_units, *self.output_units],
                strict=True,
            )
        )
        return frame

    @property
    def summary(self) -> dict[str, Any]:
        """``state_space.json``: names, units, the matrices, the eigenvalues."""
        from rotcyl.output.writers import version

        lam = self.eigenvalues
        return {
            "rotcyl_version": version(),
            "speed": self.speed,
            "form": "z' = A z + B u, y = C z + D u (deviations from steady rotation)",
            "states": [
                {"name": n, "unit": u} for n, u in zip(self.states, self.state_units, strict=True)
            ],
            "inputs": [
                {"name": n, "unit": u} for n, u in zip(self.inputs, self.input_units, strict=True)
            ],
            "outputs": [
                {"name": n, "unit": u} for n, u in zip(self.outputs, self.output_units, strict=True)
            ],
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "eigenvalues": [{"real": float(v.real), "imag": float(v.imag)} for v in lam],
            "holding_torque": self.holding_torque,
            "parameters": self.config.to_dict(),
        }

    @property
    def message(self) -> str:
        """One line: size and the slowest and fastest oscillating modes."""
        lam = self.eigenvalues
        osc = np.abs(lam[lam.imag > 0]) / (2 * np.pi)
        modes = (
            f", modes {osc.min():.4g} to {osc.max():.4g} Hz"
            if osc.size
            else ", no oscillating mode"
        )
        return (
            f"state space at {self.speed:g} rad/s: {len(self.states)} states, "
            f"{len(self.inputs)} inputs, {len(self.outputs)} outputs{modes}"
        )

    def plot(self) -> Figure:
        """Poles and the Bode diagram from the output-2 load to the speeds and torques."""
        from rotcyl.export.state_space_figures import plot_state_space

        return plot_state_space(self)

    def csv_rows(self) -> list[str]:
        """``state_space.csv``: one row per matrix entry (matrix, row, column, value, units)."""
        units = dict(
            zip(
                [*self.states, *self.inputs, *self.outputs],
                [*self.state_units, *self.input_units, *self.output_units],
                strict=True,
            )
        )
        rows = ["matrix,row,column,value,row_unit,column_unit\n"]
        blocks = (
            ("A", self.A, self.states, self.states),
            ("B", self.B, self.states, self.inputs),
            ("C", self.C, self.outputs, self.states),
            ("D", self.D, self.outputs, self.inputs),
        )
        for label, matrix, row_names, col_names in blocks:
            for i, r in enumerate(row_names):
                for j, c in enumerate(col_names):
                    value = repr(float(matrix[i, j]))
                    rows.append(f"{label},{r},{c},{value},{units[r]},{units[c]}\n")
        return rows

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write state_space.json, state_space.csv, eigenvalues.csv and figures/state_space.png."""
        folder = Path(folder)
        write_json(folder / "state_space.json", self.summary)
        write_text_atomic(folder / "state_space.csv", self.csv_rows())
        lam = self.eigenvalues
        lines = ["number,real,imag,frequency_hz,damping_ratio\n"]
        for k, v in enumerate(lam, start=1):
            mag = abs(v)
            zeta = -v.real / mag if mag > 0 else float("nan")
            lines.append(f"{k},{v.real!r},{v.imag!r},{mag / (2 * np.pi)!r},{zeta!r}\n")
        write_text_atomic(folder / "eigenvalues.csv", lines)
        if figures:
            from rotcyl.export.state_space_figures import write_state_space_figure

            write_state_space_figure(self, folder / "figures" / "state_space.png")


def _averaged(model: Any, speed: float) -> dict[str, FloatArray]:
    from rotcyl.studies.modes.linearise import averaged_matrices

    return averaged_matrices(model, speed)


def _input_forces(config: EngineConfig, model: Any, speed: float, base: FloatArray) -> FloatArray:
    """dE/du: the revolution-averaged residual's change per unit of each load [N m per N m].

    E is affine in the load torques, so the difference of two residuals is the derivative
    to round-off (no step-size error).
    """
    from rotcyl.elastic.numeric import ElasticModel

    columns = []
    for name in INPUTS:
        value = float(getattr(config.load, name))
        other = ElasticModel(config.with_values({f"load.{name}": value + 1.0}))
        columns.append(_averaged(other, speed)["residual"].mean(axis=0) - base)
    return np.array(columns).T


def linearise(config: EngineConfig, speed: float | None = None) -> Linearisation:
    """The linearisation about steady rotation at ``speed`` as A, B, C, D (module docstring).

    Parameters
    ----------
    config : EngineConfig
        Without ``[pneumatics]`` and ``[friction]``; the finite ``[stiffness]`` values set the
        states (none: the rigid engine, one state).
    speed : float, optional
        Block speed of the steady motion [rad/s]; default ``initial.omega_block``.

    Returns
    -------
    Linearisation
        ``.A .B .C .D``, the names and units, ``.system`` (python-control), ``save(dir)``.

    Raises
    ------
    ConfigError
        A config with ``[pneumatics]`` or ``[friction]``, or a speed that is not finite.

    Examples
    --------
    >>> import rotcyl
    >>> lin = rotcyl.linearise(rotcyl.preset("steel"), 50.0)
    >>> lin.states[:3], lin.A.shape
    (('omega_block', 'twist_out1_shaft', 'twist_out2_shaft'), (7, 7))
    """
    from rotcyl.elastic.numeric import ElasticModel
    from rotcyl.studies.modes.floquet import first_order_matrix

    if config.pneumatics is not None:
        raise ConfigError(
            "config has [pneumatics], which linearise cannot take: allowed is a configuration "
            "without [pneumatics] (the linearisation has no compressed-air drive)"
        )
    if config.friction.any:
        raise ConfigError(
            "[friction] is invalid with linearise: allowed is a configuration without "
            "[friction] (the linearisation of the elastic model has no friction)"
        )
    speed = float(config.initial.omega_block if speed is None else speed)
    if not np.isfinite(speed):
        raise ConfigError(f"speed = {speed!r} is invalid: allowed is a finite block speed [rad/s]")
    model = ElasticModel(config)
    avg = _averaged(model, speed)
    mass, damping, stiffness = avg["mass"], avg["damping"], avg["stiffness"]
    a = first_order_matrix(mass, damping, stiffness)
    residual = avg["residual"].mean(axis=0)
    forces = -np.linalg.solve(mass, _input_forces(config, model, speed, residual))
    defl = model.deflection_names[1:]
    m = len(defl)
    b = np.zeros((2 * m + 1, len(INPUTS)))
    b[0] = forces[0]
    b[m + 1 :] = forces[1:]
    states = ["omega_block"] + [_DEFLECTION_STATES[d][0] for d in defl]
    states += [_DEFLECTION_STATES[d][2] for d in defl]
    state_units = ["rad/s"] + [_DEFLECTION_STATES[d][1] for d in defl]
    state_units += [_DEFLECTION_STATES[d][3] for d in defl]
    c, d, outputs, units = _outputs(config, defl, a, b)
    # the mean torque that would hold the speed: the phi equation's averaged residual
    holding = float(residual[0])
    return Linearisation(
        speed=speed,
        A=a,
        B=b,
        C=c,
        D=d,
        states=tuple(states),
        inputs=INPUTS,
        outputs=tuple(outputs),
        state_units=tuple(state_units),
        input_units=("N m",) * len(INPUTS),
        output_units=tuple(units),
        holding_torque=holding,
        config=config,
    )


def _outputs(
    config: EngineConfig, defl: tuple[str, ...], a: FloatArray, b: FloatArray
) -> tuple[FloatArray, FloatArray, list[str], list[str]]:
    """C, D, names and units of the speeds and shaft loads (module docstring)."""
    m = len(defl)
    n = 2 * m + 1
    ig = config.transmission.gear_ratio
    mass, damp, stiff = config.mass, config.damping, config.stiffness

    def unit(i: int) -> FloatArray:
        e = np.zeros(n)
        e[i] = 1.0
        return e

    rows_c: list[FloatArray] = []
    rows_d: list[FloatArray] = []
    names: list[str] = []
    units: list[str] = []

    def add(name: str, u: str, c_row: FloatArray, d_row: FloatArray | None = None) -> None:
        names.append(name)
        units.append(u)
        rows_c.append(c_row)
        rows_d.append(np.zeros(len(INPUTS)) if d_row is None else d_row)

    add("omega_block", "rad/s", unit(0))
    shafts = (
        ("d1", "omega_out1", "torque_out1_shaft", ig, mass.output1_inertia, "output1_shaft", 0),
        ("d2", "omega_out2", "torque_out2_shaft", 1.0, mass.output2_inertia, "output2_shaft", 1),
    )
    for coord, speed_name, _torque, ratio, *_ in shafts:
        row = ratio * unit(0)
        if coord in defl:
            row = row + unit(m + 1 + defl.index(coord))
        add(speed_name, "rad/s", row)
    for coord, _, torque_name, ratio, inertia, spring, load_index in shafts:
        if coord in defl:
            i = defl.index(coord)
            k, c = getattr(stiff, spring), getattr(damp, spring)
            add(torque_name, "N m", -(k * unit(1 + i) + c * unit(m + 1 + i)))
        else:
            # I theta'' + c theta' + T, theta = ratio phi, phi'' = A[0] z + B[0] u
            c_row = inertia * ratio * a[0] + damp.output * ratio * unit(0)
            d_row = inertia * ratio * b[0]
            d_row[load_index] += 1.0
            add(torque_name, "N m", c_row, d_row)
    if "dr" in defl:
        i = defl.index("dr")
        add("rod_force", "N", stiff.rod * unit(1 + i) + damp.rod * unit(m + 1 + i))
    return np.array(rows_c), np.array(rows_d), names, units
