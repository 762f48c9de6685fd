"""The multibody model with compliant bearings: the radial load split by the structure.

``simulation.model = "mbs-compliant"``. The rigid multibody model leaves out the redundant
x-equation of the crank bearing at E, so E carries no radial load (:mod:`rotcyl.mbs.build`).
Here both bearings give way radially instead: the block bearing at O keeps its z-equation
(a coordinate constraint) and gets a spring-damper on the block's x-coordinate of stiffness
``bearings.block_radial_stiffness``; the crank bearing at E keeps its z-equation and gets a
spring-damper on the crank's x-coordinate of stiffness ``bearings.crank_radial_stiffness``.
The pins and the guides stay rigid joints. The loop then has one more degree of freedom,
the rigid shift of the whole mechanism along OE, whose springs carry the radial load in
the ratio of their stiffnesses: the force method (:mod:`rotcyl.loads.split`) with rigid
pins and guides is its quasi-static limit.

Each spring has the same viscous damper, ``d = 2 (m_p + m_s)`` x :data:`DECAY_RATE`, so that
the shift mode's start transient (the springs start unstretched) decays at
:data:`DECAY_RATE` whatever the stiffness. The split then differs from the quasi-static one
by the dynamic amplification of the shift mode, O(Omega^2 (m_p + m_s) / k), and by the
damper's share, O(d Omega / k): both fall as 1/k (``tests/mbs/test_compliant.py``
measures it). A crank bearing of stiffness 0 is the rigid multibody model's split.

Reactions: ``force_O_x`` and ``force_E_x`` are the spring-damper forces on the block and the
crank (-k dx - d dx'), ``force_O_z`` the multiplier of O's z-equation; the others are those
of :mod:`rotcyl.mbs.outputs`. The energy columns add the springs' energy to
``energy_potential`` and their dampers' dissipation (trapezoidal rule over the samples) to
``energy_dissipated``.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np
from exudyn import itemInterface as eii

from rotcyl.errors import ConfigError
from rotcyl.loads.system import refuse
from rotcyl.mbs.build import MbsModel, build_mbs
from rotcyl.progress import ProgressFn
from rotcyl.results import SimulationResult, sample_times

if TYPE_CHECKING:
    from rotcyl.config.parameters import EngineConfig

#: Decay rate of the shift mode's start transient [1/s] (set by the bearing dampers).
DECAY_RATE = 200.0


def bearing_damping(config: EngineConfig) -> float:
    """Viscous coefficient of each bearing's radial damper [N s/m] (module docstring)."""
    return 2.0 * (config.mass.piston_mass + config.mass.aux_stone_mass) * DECAY_RATE


def build_compliant(config: EngineConfig) -> MbsModel:
    """The multibody system with both bearings radially compliant (module docstring).

    Parameters
    ----------
    config : EngineConfig
        Engine configuration; ``[bearings]`` gives the radial stiffnesses [N/m].

    Returns
    -------
    MbsModel
        With joints ``bearing_O_z`` (the kept z-equation of O) and ``spring_O_x``,
        ``spring_E_x`` (the spring-dampers); ``bearing_O`` is inactive.
    """
    model = build_mbs(config)
    mbs = model.mbs
    b = config.bearings
    damping = bearing_damping(config)
    r = config.geometry.crank_radius
    mbs.SetObjectParameter(model.joints["bearing_O"], "activeConnector", False)
    ground = mbs.AddNode(eii.NodePointGround())
    m_ground = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def coord(name: str, k: int) -> int:
        return int(
            mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=model.nodes[name], coordinate=k))
        )

    model.joints["bearing_O_z"] = int(
        mbs.AddObject(eii.ObjectConnectorCoordinate(markerNumbers=[m_ground, coord("block", 1)]))
    )
    model.joints["spring_O_x"] = int(
        mbs.AddObject(
            eii.ObjectConnectorCoordinateSpringDamper(
                markerNumbers=[m_ground, coord("block", 0)],
                stiffness=b.block_radial_stiffness,
                damping=damping,
            )
        )
    )
    model.joints["spring_E_x"] = int(
        mbs.AddObject(
            eii.ObjectConnectorCoordinateSpringDamper(
                markerNumbers=[m_ground, coord("crank", 0)],
                stiffness=b.crank_radial_stiffness,
                damping=damping,
                offset=r,
            )
        )
    )
    mbs.Assemble()
    for name, node in model.nodes.items():
        model.ode2[name] = np.asarray(mbs.systemData.GetNodeLTGODE2(node), dtype=int)
    for name in ("bearing_O_z", *[k for k in model.joints if not k.startswith("spring")]):
        model.ae[name] = np.asarray(mbs.systemData.GetObjectLTGAE(model.joints[name]), dtype=int)
    return model


def simulate_compliant(
    config: EngineConfig, *, step: float | None = None, progress: ProgressFn | None = None
) -> SimulationResult:
    """Simulate the multibody model with radially compliant bearings at O and E.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration (``[bearings]``: the radial stiffnesses).
    step : float, optional
        Integration step [s]; default that of :func:`rotcyl.mbs.default_step`.
    progress : callable, optional
        Handed the fraction of the samples recorded [-].

    Returns
    -------
    SimulationResult
        ``model = "mbs-compliant"``, the columns of the multibody model (module docstring
        for the bearing reactions) and ``bearing_shift`` [m], the block centre's x.

    Raises
    ------
    ConfigError
        With ``[friction]`` (this model has no friction).
    RuntimeError
        ``"mbs solve failed: ..."`` as :func:`rotcyl.mbs.simulate_mbs`.
    """
    from rotcyl.mbs import solve  # the fixed-step generalized-alpha solve and its recorder
    from rotcyl.mbs.outputs import state_columns

    if config.friction.any:
        raise ConfigError(
            "[friction] is invalid with simulation.model = 'mbs-compliant': allowed is "
            "simulation.model = 'rigid' (or the compressed-air run on it)"
        )
    refuse(config, "mbs-compliant")  # no load laws, [vehicle] or [control] in Exudyn
    if config.simulation.kernel == "compiled":
        raise ConfigError(
            "simulation.kernel = 'compiled' is invalid with simulation.model = 'mbs-compliant': "
            "the multibody model steps in Exudyn's own solver; allowed are 'auto' and 'numpy'"
        )
    sim = config.simulation
    h = solve._fit_step(sim.output_dt, step if step is not None else solve.default_step(config))
    n_steps = solve._check_budget(config, h, f"the step {h:.3g} s")
    t_grid = sample_times(sim.t_end, sim.output_dt)
    start = time.perf_counter()
    model = build_compliant(config)
    recorder = solve._Recorder(model, t_grid, tol=1e-6 * h, progress=progress)
    stats = solve._solve(model, recorder, [(0.0, sim.t_end, n_steps)])
    wall = time.perf_counter() - start
    q, v, a, lam = recorder.q, recorder.v, recorder.a, recorder.lam
    if recorder.next_sample != t_grid.size or not np.all(np.isfinite(lam)):
        raise solve.MbsSolverError(
            f"mbs solve failed: non-finite or incomplete states ({recorder.next_sample} of "
            f"{t_grid.size} samples recorded)"
        )
    columns = state_columns(model, t_grid, q, v, a, lam, recorder.e_diss)
    b, damping, r = config.bearings, bearing_damping(config), config.geometry.crank_radius
    ib, ic = model.ode2["block"], model.ode2["crank"]
    x_o, v_o = q[:, ib[0]], v[:, ib[0]]
    x_e, v_e = q[:, ic[0]] - r, v[:, ic[0]]
    columns["force_O_x"] = -b.block_radial_stiffness * x_o - damping * v_o
    columns["force_O_z"] = -lam[:, model.ae["bearing_O_z"][0]]
    columns["force_E_x"] = -b.crank_radial_stiffness * x_e - damping * v_e
    columns["energy_potential"] = columns["energy_potential"] + 0.5 * (
        b.block_radial_stiffness * x_o**2 + b.crank_radial_stiffness * x_e**2
    )
    power = damping * (v_o**2 + v_e**2)
    steps = np.diff(t_grid)
    columns["energy_dissipated"] = columns["energy_dissipated"] + np.concatenate(
        [[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * steps)]
    )
    columns["bearing_shift"] = x_o
    return SimulationResult(
        model="mbs-compliant",
        config=config,
        t=t_grid,
        columns=columns,
        solver={
            "method": f"exudyn GeneralizedAlpha (index 3, rho_inf = {solve.SPECTRAL_RADIUS})",
            "step": h,
            "n_steps": n_steps,
            "bearing_damping": damping,
            "compliant": "radial springs at O and E (bearings.*_radial_stiffness), pins and "
            "guides rigid",
            "wall_time_s": wall,
            **stats,
        },
    )
