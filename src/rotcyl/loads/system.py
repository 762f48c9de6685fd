"""The engine in a system: load laws, vehicle and controller as one packed model.

:func:`system_of` turns a config's ``[load]`` laws, ``[vehicle]`` and ``[control]`` into a
:class:`SystemLoads`: the flat array the kernel functions of
:mod:`rotcyl.loads.system_kernel` read, the system's five extra states (appended to a
model's own) and the result columns built from them. Each model's right-hand side calls
the same kernel functions, as plain Python on its numpy path and compiled inside its
generated module on the compiled path (:func:`kernel_text`), so the two kernels agree.

A model that has no such path refuses the config (:func:`refuse`), one line naming the
model and the keys.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig
from rotcyl.config.system import check_run_coverage, has_system, system_keys
from rotcyl.errors import ConfigError
from rotcyl.loads import system_kernel as sk
from rotcyl.loads.control import pack_control
from rotcyl.loads.laws import pack_laws
from rotcyl.loads.vehicle import pack_vehicle

#: Names of the system's states (after a model's own), in the kernel's order.
STATE_NAMES = ("pi_integral", "work_load_law", "energy_electrical", "work_vehicle", "work_traction")

#: The column of the set point and of the actuator, by ``control.measure`` / ``actuator``.
SET_COLUMN = {"vehicle_speed": "set_vehicle_speed", "block_speed": "set_omega_block"}
ACTUATOR_COLUMN = {
    "supply_pressure": "actuator_supply_pressure",
    "cutoff": "actuator_cutoff",
    "drive_torque": "actuator_drive_torque",
}


@dataclass(frozen=True)
class SystemLoads:
    """A config's load laws, vehicle and controller, packed.

    Attributes
    ----------
    config : EngineConfig
        The config.
    sp : ndarray
        The packed array of :mod:`rotcyl.loads.system_kernel` (header, then tables).
    """

    config: EngineConfig
    sp: FloatArray

    @property
    def n_states(self) -> int:
        """The system's states appended to a model's [-]."""
        return sk.N_STATES

    @property
    def controlled(self) -> bool:
        """True with a ``[control]``."""
        return self.config.control is not None

    @property
    def actuator(self) -> str | None:
        """``control.actuator`` (None without a controller)."""
        ctl = self.config.control
        return None if ctl is None else ctl.actuator

    def initial_states(self) -> FloatArray:
        """The system's states at t = 0: zero integral (u starts at u0 + K_p e) and no work."""
        return np.zeros(sk.N_STATES)

    def actuator_at_into(self, t: float, omega: float, pi_state: float, d: FloatArray) -> float:
        """u of a rigid mechanism at block speed ``omega`` (the numpy kernel), D_* into ``d``."""
        return float(sk.actuator(t, omega, omega, pi_state, self.sp, d))

    def drive_settings(self, u: float) -> dict[str, float]:
        """The air drive's settings from the actuator ``u`` (``AirDrive.rates`` keywords)."""
        if self.actuator == "supply_pressure":
            return {"set_pressure": u}
        if self.actuator == "cutoff":
            return {"cutoff": u}
        return {}

    def shaft(
        self,
        t: float,
        omega: float,
        n_mech: float,
        j: float,
        free: bool,
        y: FloatArray,
        dy: FloatArray,
        base: int,
        d: FloatArray,
    ) -> float:
        """The system's generalised force on a rigid block [N m]; its state rates into ``dy[base:]``.

        Free: the block's acceleration from :func:`~rotcyl.loads.system_kernel.shaft_1dof`
        (in ``d[D_ALPHA]``); held or prescribed: at zero acceleration.
        """
        dz = np.zeros(sk.N_STATES)
        u = float(d[sk.D_U])
        if free:
            sk.shaft_1dof(t, omega, n_mech, j, u, self.sp, dz, d)
        else:
            sk.force_1dof(t, omega, 0.0, u, self.sp, dz, d)
        dy[base : base + sk.N_STATES] = dz
        return float(d[sk.D_QSYS])

    def columns(
        self,
        diag: FloatArray,
        z: FloatArray,
        theta2: FloatArray,
    ) -> dict[str, FloatArray]:
        """The system's result columns.

        Parameters
        ----------
        diag : ndarray
            Kernel diagnostics of the samples, shape (samples, N_DIAG).
        z : ndarray
            The system's states at the samples, shape (5, samples).
        theta2 : ndarray
            Output 2's angle [rad] (the block's in a rigid mechanism), for the distance.
        """
        cfg = self.config
        out: dict[str, FloatArray] = {}
        if cfg.load.has_laws:
            out["torque_load_law"] = diag[:, sk.D_TLAW].copy()
            out["power_load_law"] = diag[:, sk.D_PLAW].copy()
            out["work_load_law"] = z[sk.Z_LOAD].copy()
            if cfg.load.generator_constant > 0.0:
                out["torque_generator"] = diag[:, sk.D_TGEN].copy()
                out["power_electrical"] = diag[:, sk.D_PELEC].copy()
                out["energy_electrical"] = z[sk.Z_ELEC].copy()
        veh = cfg.vehicle
        if veh is not None:
            out["vehicle_speed"] = diag[:, sk.D_VSPEED].copy()
            out["distance"] = (theta2 - theta2[0]) * veh.wheel_radius / veh.final_drive_ratio
            out["vehicle_acceleration"] = diag[:, sk.D_VACC].copy()
            out["traction_force"] = diag[:, sk.D_FTRAC].copy()
            out["road_load"] = diag[:, sk.D_FROAD].copy()
            out["torque_vehicle"] = diag[:, sk.D_TVEH].copy()
            out["power_traction"] = out["traction_force"] * out["vehicle_speed"]
            out["power_driveline_loss"] = diag[:, sk.D_PLOSS].copy()
            out["work_vehicle"] = z[sk.Z_VEHICLE].copy()
            out["work_traction"] = z[sk.Z_WHEELS].copy()
        ctl = cfg.control
        if ctl is not None:
            out[SET_COLUMN[ctl.measure]] = diag[:, sk.D_SET].copy()
            name = ACTUATOR_COLUMN[ctl.actuator]
            out[name] = diag[:, sk.D_U].copy()
            out[f"{name}_unclipped"] = diag[:, sk.D_URAW].copy()
        return out

    def applied(self, diag: FloatArray) -> dict[str, FloatArray]:
        """The system's torques on the shafts [N m], for the reaction columns.

        ``torque_out1``/``torque_out2`` resist the outputs (the laws on ``load.law_output``,
        the vehicle's T_s on output 2); ``torque_O`` drives the block (a drive-torque
        actuator), a couple from the ground (:class:`rotcyl.loads.AppliedLoads`).
        """
        law = diag[:, sk.D_TLAW]
        zero = np.zeros_like(law)
        on1 = self.config.load.has_laws and self.config.load.law_output == 1
        on2 = self.config.load.has_laws and not on1
        return {
            "torque_out1": law.copy() if on1 else zero,
            "torque_out2": (law if on2 else zero) + diag[:, sk.D_TVEH],
            "torque_O": diag[:, sk.D_U].copy() if self.actuator == "drive_torque" else zero,
        }

    def with_shaft_torques(
        self, reactions: dict[str, FloatArray], diag: FloatArray
    ) -> dict[str, FloatArray]:
        """``reactions`` with the system's output torques in ``torque_out1/2_shaft``.

        The output shafts' torque balances are the only reactions an output load enters
        (:func:`rotcyl.loads.newton_euler.reactions`: t_i = I_oi a_i + T_i + b_o w_i), so the
        system's torques add to those two columns.
        """
        torques = self.applied(diag)
        out = dict(reactions)
        out["torque_out1_shaft"] = out["torque_out1_shaft"] + torques["torque_out1"]
        out["torque_out2_shaft"] = out["torque_out2_shaft"] + torques["torque_out2"]
        return out

    def check_table(self, diag: FloatArray, t: FloatArray) -> None:
        """Refuse a run whose output speed left ``load.torque_speed_table`` (no extrapolation).

        Raises
        ------
        ConfigError
            Naming the key, the time and the table's speed range.
        """
        table = self.config.load.torque_speed_table
        if table is None or self.config.load.torque_speed_extrapolate:
            return
        outside = np.flatnonzero(diag[:, sk.D_OUTSIDE] > 0.0)
        if outside.size:
            refuse_outside(self.config, float(t[outside[0]]))


def steady_torque(system: SystemLoads | None, omega: float) -> float:
    """The system's torque resisting the block at steady speed ``omega`` [N m] (rigid mechanism).

    The laws at their output's speed reduced to the block and the vehicle's road load
    through its final drive (kappa R), at t = 0 and no controller: what a study of steady
    running adds to the constant loads (:func:`rotcyl.config.system.refuse_system` with
    ``steady``). 0 without a system.
    """
    if system is None:
        return 0.0
    d = np.zeros(sk.N_DIAG)
    return -float(sk.force_1dof(0.0, float(omega), 0.0, 0.0, system.sp, np.zeros(sk.N_STATES), d))


def steady_inertia(system: SystemLoads | None) -> float:
    """The vehicle's inertia at output 2 while the engine drives it, J_dt + J_m / eta [kg m^2]."""
    if system is None or system.config.vehicle is None:
        return 0.0
    v = system.config.vehicle
    ratio = v.wheel_radius / v.final_drive_ratio
    return v.drivetrain_inertia + v.mass * ratio * ratio / v.final_drive_efficiency


def refuse_outside(config: EngineConfig, t: float) -> None:
    """The one-line error of an output speed beyond ``load.torque_speed_table`` at time ``t``."""
    table = config.load.torque_speed_table
    assert table is not None
    raise ConfigError(
        f"load.torque_speed_table covers output {config.load.law_output} speeds "
        f"{table[0][0]:g} to {table[-1][0]:g} rad/s and the run left it at t = {t:.6g} s: "
        "allowed is a table over the run's speeds, or load.torque_speed_extrapolate = true"
    )


def pack(config: EngineConfig) -> FloatArray:
    """The packed array of ``config``'s system (header and tables, see the kernel module)."""
    sp = np.zeros(sk.HEADER)
    data: list[FloatArray] = []
    pack_laws(config.load, sp, data)
    pack_vehicle(config.vehicle, sp)
    pack_control(config, sp, data)
    sp[sk.GEAR] = config.transmission.gear_ratio
    if sp[sk.TT] == 0.0:
        sp[sk.TT] = 1.0  # no controller: never divided by, but finite
    return np.concatenate([sp, *data]) if data else sp


def system_of(config: EngineConfig, t_end: float | None = None) -> SystemLoads | None:
    """The packed system of ``config``, or None when it has none (the model runs as before).

    Parameters
    ----------
    config : EngineConfig
        The run's config.
    t_end : float, optional
        The run's end [s]: a load file or a profile (not repeated) must reach it.

    Raises
    ------
    ConfigError
        A load file or speed profile that ends before ``t_end``.
    """
    if not has_system(config):
        return None
    if t_end is not None:
        check_run_coverage(config, t_end)
    return SystemLoads(config=config, sp=pack(config))


def refuse(config: EngineConfig, model: str, where: str = "", allowed: str = "") -> None:
    """Raise the one-line ConfigError of a model that cannot honour the system keys.

    ``where`` qualifies the model (``"with [pneumatics]"``); ``allowed`` says what runs them.
    """
    if not has_system(config):
        return
    qualifier = f" {where}" if where else ""
    allowed = allowed or "simulation.model = 'rigid' (and 'elastic' without [pneumatics])"
    raise ConfigError(
        f"simulation.model = {model!r}{qualifier} cannot honour "
        f"{', '.join(system_keys(config))}: allowed is {allowed}"
    )


def kernel_text() -> str:
    """The kernel module's source, for a generated module (compiled there with numba)."""
    return inspect.getsource(sk)


def njit_kernel_lines() -> str:
    """Lines that compile each function of the kernel with ``numba.njit(cache=True)``."""
    return "\n".join(
        f'{name} = numba.njit(cache=True, error_model="numpy")({name})' for name in sk.SYSTEM_KERNEL
    )


def table_1dof(
    system: SystemLoads,
    t: FloatArray,
    omega: FloatArray,
    n_mech: FloatArray,
    j: FloatArray,
    pi_state: FloatArray,
    free: bool,
    module: Any = None,
) -> FloatArray:
    """Kernel diagnostics of a rigid mechanism's samples (numpy kernel, or ``module``'s compiled one)."""
    fn = sk.table_1dof if module is None else module.table_1dof
    args = [np.ascontiguousarray(a, dtype=float) for a in (t, omega, n_mech, j, pi_state)]
    return np.asarray(fn(*args, 1.0 if free else 0.0, system.sp), dtype=float)
