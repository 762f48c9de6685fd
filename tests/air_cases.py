"""The cases of the compiled air kernel's tests (shared by test_compiled_air and
test_compiled_columns): configs over every air-path section, and random states."""

from __future__ import annotations

import math

import numpy as np

import rotcyl
from helpers import EVERY_LOSS
from rotcyl.air.gas import CoolPropAir
from rotcyl.coupled.engine import PneumaticEngine

IDEAL_TANK = ["pneumatics.gas='ideal'"]
LEAKS = [item for item in EVERY_LOSS if item.startswith("leakage.")]
LINES = [item for item in EVERY_LOSS if item.startswith("lines.")]
HEAT = [item for item in EVERY_LOSS if item.startswith("heat.")]
CASES = {
    "shop-air": ("shop-air", []),
    "tank": ("pneumobil", IDEAL_TANK),
    "leakage": ("shop-air", LEAKS),
    "lines": ("shop-air", LINES),
    "lines-no-droop": ("shop-air", [*LINES[:-1], "lines.regulator_droop=0"]),
    "exhaust-line": ("shop-air", [x for x in LINES if "exhaust" in x or "muffler" in x]),
    "heat": ("shop-air", HEAT),
    "heat-constant-lumped": ("shop-air", [x for x in HEAT if "model" not in x]),
    "every-loss-tank": ("pneumobil", [*IDEAL_TANK, *EVERY_LOSS]),
    # CoolProp's real gas, evaluated in numba by rotcyl.air.helmholtz
    "real-gas-tank": ("pneumobil", []),
    "real-gas-every-loss": ("pneumobil", EVERY_LOSS),
    "real-gas-lines": ("shop-air", ["pneumatics.gas='coolprop'", *LINES]),
}


def _coldest(diag: dict) -> tuple[float, float]:
    """The lowest temperature [K] and pressure [Pa] of the air anywhere (aux[2], aux[3])."""
    pairs = [("T", "p")]
    if "p_tank" in diag:
        pairs += [("T_tank", "p_tank"), ("T_supply", "p_supply")]
    if "T_exhaust_line" in diag:
        pairs.append(("T_exhaust_line", "p_exhaust"))
    if "T_supply_line" in diag:
        pairs.append(("T_supply_line", "p_valve_inlet"))
    temps = np.concatenate([np.atleast_1d(diag[t]) for t, _ in pairs])
    pressures = np.concatenate([np.atleast_1d(diag[p]) for _, p in pairs])
    return float(temps.min()), float(pressures.min())


def _engine(case: str) -> PneumaticEngine:
    name, overrides = CASES[case]
    return PneumaticEngine(rotcyl.preset(name, [*overrides, "simulation.kernel='compiled'"]))


def _states(eng: PneumaticEngine, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """Random unscaled states over the whole valid range (and past it)."""
    pn, d = eng.pn, eng.drive
    p_a, p_s = pn.ambient_pressure, d.p_supply_nominal
    r_gas = d.gas.gas_constant
    pa = pn
    edges = [pa.admission_start, pa.admission_end, pa.exhaust_start, pa.exhaust_end]

    def pressure(near: float) -> float:
        kind = rng.integers(4)
        if kind == 0:  # anywhere, ambient/5 .. 1.5 supply
            return rng.uniform(0.2 * p_a, 1.5 * p_s)
        if kind == 1:  # the laminar band of a supply or exhaust path, either direction
            ref = near if rng.random() < 0.5 else (p_a if rng.random() < 0.5 else p_s)
            return ref * (1.0 + rng.uniform(-1.5e-3, 1.5e-3))
        if kind == 2:  # exactly the pressure on the other side
            return near
        return rng.uniform(p_a, p_s)

    out = []
    for _ in range(n):
        y = eng.initial_state(0.0, 0.0)
        u = rng.random()
        if u < 0.5:  # at a port edge: closed, on the ramp, open
            tdc = 0.0 if rng.random() < 0.5 else math.pi
            phi = tdc + rng.choice(edges) + rng.uniform(-1.5, 1.5) * pn.port_ramp
            phi += 2.0 * math.pi * rng.integers(-3, 4)
        else:
            phi = rng.uniform(-20.0, 20.0)
        y[0], y[1] = phi, rng.uniform(-400.0, 400.0)
        volume, _ = eng.geometry.volumes(float(phi))
        for i in (0, 1):
            t = rng.uniform(150.0, 600.0)
            p = pressure(p_s if rng.random() < 0.5 else p_a)
            y[2 + i], y[4 + i] = p * volume[i] / (r_gas * t), t
        y[6:18] = rng.normal(size=12) * eng.scale[6:18]  # counters: never fed back
        if eng.tank is not None:
            t = rng.uniform(200.0, 400.0)
            reg = eng.tank.regulator_pressure
            p = rng.choice([rng.uniform(0.3, 3.0), rng.uniform(0.998, 1.002)]) * reg
            if isinstance(d.gas, CoolPropAir) and rng.random() < 0.5:  # a charged tank
                p = rng.uniform(reg, eng.tank.initial_pressure)
            y[18], y[19] = p * eng.tank.volume / (r_gas * t), t
        path = d.path
        if path is not None:
            k = d.extra_offset(eng.layout)
            y[k : k + 6] = rng.normal(size=6) * eng.scale[k : k + 6]
            for index, volume_line, ref in (
                (path.exhaust_index, path.lines.exhaust_volume, p_a),
                (path.supply_index, path.lines.supply_volume, p_s),
            ):
                if index is not None:
                    t = rng.uniform(200.0, 450.0)
                    y[k + index] = pressure(ref) * float(volume_line) / (r_gas * t)
                    y[k + index + 1] = t
            if path.wall_index is not None:
                y[k + path.wall_index : k + path.wall_index + 2] = rng.uniform(250.0, 400.0, 2)
        out.append(y)
    return out
