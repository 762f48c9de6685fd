"""Speed- and time-dependent loads on one output shaft (``[load]`` laws), packed for the kernels.

The laws of ``load.law_output`` (docs/system.md, "Load laws"), each optional, add up to
one torque T_law resisting that output's forward rotation at its own speed w:

* the polynomial T = a + b w + c w^2 (``load.torque_speed``);
* the table (``load.torque_speed_table``), linear between its rows, refused beyond them
  unless ``load.torque_speed_extrapolate`` (then its end segments continue);
* the time series of ``load.load_file``, linear in time (it must cover the run);
* the generator T = k w (``load.generator_constant``), whose electrical power is
  eta k w^2 (``load.generator_efficiency``).

:func:`pack_laws` writes them into the system's flat array (:mod:`rotcyl.loads.system_kernel`
evaluates it); :func:`law_torque` is the same law on arrays, for users and for checking.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.system import Load
from rotcyl.loads import system_kernel as sk
from rotcyl.series_file import read_series


def pack_laws(load: Load, sp: FloatArray, data: list[FloatArray]) -> None:
    """Write ``load``'s laws into the header ``sp`` and their tables onto ``data``.

    ``data`` holds the arrays that follow the header, in order; an offset is the header's
    length plus the sizes of the arrays before.
    """
    if not load.has_laws:
        return
    sp[sk.LAW_OUTPUT] = float(load.law_output)
    if load.torque_speed is not None:
        sp[sk.POLY_ON] = 1.0
        sp[sk.POLY_A], sp[sk.POLY_B], sp[sk.POLY_C] = load.torque_speed
    sp[sk.GEN_K], sp[sk.GEN_ETA] = load.generator_constant, load.generator_efficiency
    if load.torque_speed_table is not None:
        table = np.array(load.torque_speed_table, dtype=float)
        sp[sk.TAB_N] = table.shape[0]
        sp[sk.TAB_OFF] = offset(data)
        sp[sk.TAB_EXTRAP] = 1.0 if load.torque_speed_extrapolate else 0.0
        data.append(np.concatenate([table[:, 0], table[:, 1]]))
    if load.load_file is not None:
        series = read_series(load.load_file, "torque", "load.load_file")
        sp[sk.FILE_N] = series.t.size
        sp[sk.FILE_OFF] = offset(data)
        data.append(np.concatenate([series.t, series.value]))


def offset(data: list[FloatArray]) -> int:
    """Index in the packed array where the next array of ``data`` starts."""
    return sk.HEADER + sum(int(a.size) for a in data)


def law_torque(load: Load, t: ArrayLike, omega_out: ArrayLike) -> FloatArray:
    """T_law [N m] of ``load``'s laws at times ``t`` [s] and output speeds ``omega_out`` [rad/s].

    Vectorised (numpy), the formulas of the kernel; a speed beyond a table without
    extrapolation takes the table's end value here (a run refuses it).

    Examples
    --------
    >>> from rotcyl.config.system import Load
    >>> load = Load(output1_torque=0, output2_torque=0, block_drive_torque=0,
    ...             torque_speed=[1.0, 0.1], generator_constant=0.05)
    >>> float(law_torque(load, 0.0, 10.0))
    2.5
    """
    t, w = np.broadcast_arrays(np.asarray(t, dtype=float), np.asarray(omega_out, dtype=float))
    torque = np.zeros(w.shape)
    if load.torque_speed is not None:
        a, b, c = load.torque_speed
        torque = torque + a + b * w + c * w * w
    if load.torque_speed_table is not None:
        table = np.array(load.torque_speed_table, dtype=float)
        values = np.interp(w, table[:, 0], table[:, 1])
        if load.torque_speed_extrapolate:
            low, high = w < table[0, 0], w > table[-1, 0]
            s0 = (table[1, 1] - table[0, 1]) / (table[1, 0] - table[0, 0])
            s1 = (table[-1, 1] - table[-2, 1]) / (table[-1, 0] - table[-2, 0])
            values = np.where(low, table[0, 1] + s0 * (w - table[0, 0]), values)
            values = np.where(high, table[-1, 1] + s1 * (w - table[-1, 0]), values)
        torque = torque + values
    if load.load_file is not None:
        series = read_series(load.load_file, "torque", "load.load_file")
        torque = torque + np.interp(t, series.t, series.value)
    return torque + load.generator_constant * w
