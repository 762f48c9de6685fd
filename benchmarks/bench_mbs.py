"""Benchmark of the Exudyn multibody model on the paper case.

The paper case is symmetric (piston centre of mass at the pin, equal piston and stone
masses), so its reduced inertia and potential are constant and the exact block speed is
the initial 20 rad/s; the piston-unit velocity is exactly 2 r omega (-sin 2phi, cos 2phi).
The errors below are measured against these closed forms.

Run directly (``python benchmarks/bench_mbs.py``) or call :func:`run`.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from rotcyl.config.parameters import preset_config
from rotcyl.mbs import simulate_mbs


def run(t_end: float = 2.0) -> dict[str, Any]:
    """Time the mbs run of the paper case and measure its error against the closed form.

    Parameters
    ----------
    t_end : float
        Simulated time [s].

    Returns
    -------
    dict
        ``wall_time_s`` (build + solve + post-processing [s]), ``solver_wall_time_s``,
        ``step`` [s], ``n_steps``, ``omega_rel_error`` and ``piston_velocity_rel_error``
        (max abs error / max abs exact value [-]), ``energy_balance_residual`` [-] and
        ``constraint_residual`` [m].
    """
    config = preset_config("paper", ['simulation.model="mbs"', f"simulation.t_end={t_end!r}"])
    start = time.perf_counter()
    result = simulate_mbs(config)
    wall = time.perf_counter() - start

    r = config.geometry.crank_radius
    omega0 = config.initial.omega_block
    phi, omega = result["phi_block"], result["omega_block"]
    v_exact = 2.0 * r * omega0 * np.stack([-np.sin(2.0 * phi), np.cos(2.0 * phi)], axis=1)
    v = np.stack([result["piston_vx"], result["piston_vz"]], axis=1)
    return {
        "model": "mbs",
        "case": "paper",
        "t_end": t_end,
        "wall_time_s": wall,
        "solver_wall_time_s": result.solver["wall_time_s"],
        "step": result.solver["step"],
        "n_steps": result.solver["n_steps"],
        "omega_rel_error": float(np.max(np.abs(omega - omega0)) / abs(omega0)),
        "piston_velocity_rel_error": float(np.max(np.abs(v - v_exact)) / np.max(np.abs(v_exact))),
        "energy_balance_residual": result.energy_balance_residual(),
        "constraint_residual": result.constraint_residual,
    }


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key:28s} {value}")
