"""Model evaluations of an identification, batched or in parallel, and their finite differences.

:class:`Evaluator` turns parameter vectors into model vectors (every record's prediction,
stacked in the order of the measured vector). It runs each record

* through the rigid batch (:func:`rotcyl.rigid.batch.simulate_batch`, as
  ``rotcyl.simulate_many``) when its config and every fitted key allow it and the call
  holds at least :data:`BATCH_MIN` vectors (a Jacobian's): all of them in one stacked
  solve, which shares its time steps among them, so a finite difference sees no
  step-size noise;
* otherwise one run (or one steady point of a torque-speed record) per task, in a process
  pool of ``workers`` (one worker: in this process).

:func:`jacobian` takes central differences with a relative step h (one-sided at a bound),
all 2p perturbed vectors in one call. The step balances truncation (h^2) against the
model's own noise ε (its solver tolerance): h = ε^(1/3) (:func:`difference_step`).

A model evaluation is one record run for one parameter vector (a torque-speed record: one
steady point); the progress bar counts them against a budget.
"""

from __future__ import annotations

import math
import multiprocessing
from collections.abc import Sequence
from types import TracebackType
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.progress import ProgressFn
from rotcyl.studies.identify.keys import FitParameter
from rotcyl.studies.identify.residuals import (
    STEADY_TOL,
    RecordModel,
    measured_vector,
    predict,
    predict_batch,
    record_values,
    steady_point,
)

#: Fewest parameter vectors of one call that a batchable record runs as one batch [-]
#: (``simulation.kernel = "numpy"``: 2). The stacked numpy right-hand side costs about as
#: much per call for 1 to 64 designs, while a single run has the compiled kernel: measured
#: on a 3 s paper coast-down, 90 ms a batch of 1 to 8 against 5 ms a single run; on a 4 s
#: coast-down of the shop-air mechanism (gravity, unequal masses), 0.8 s against 0.18 s.
#: From 8 vectors (a Jacobian of 4 parameters) the batch is the faster on the heavier runs.
BATCH_MIN = 8


def _batch_min(model: RecordModel) -> int:
    return 2 if model.config.simulation.kernel == "numpy" else BATCH_MIN


def _task(
    task: tuple[int, int, int, RecordModel, dict[str, float]],
) -> tuple[int, int, int, FloatArray]:
    """One model evaluation in a pool process: ``(record, design, point, values)``."""
    r, i, k, model, values = task
    if k < 0:
        return r, i, k, predict(model, values)
    cfg = model.config.with_values(values)
    return r, i, k, steady_point(cfg, model.record, k)


def _start_worker() -> None:
    """Pool initializer: the parent handles Ctrl-C; a worker dies with its parent."""
    import signal

    from rotcyl.studies.map.point import _die_with_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)
    _die_with_parent()


class Evaluator:
    """Model vectors of parameter vectors (see the module docstring); a context manager.

    Parameters
    ----------
    models : sequence of RecordModel
        The records and their configs.
    params : sequence of FitParameter
        The fitted parameters, in the order of a parameter vector.
    workers : int
        Processes for the records the batch cannot run [-].
    progress : callable, optional
        Handed the model evaluations done over ``budget`` [-].
    budget : float
        The evaluations the progress bar counts up to.
    """

    def __init__(
        self,
        models: Sequence[RecordModel],
        params: Sequence[FitParameter],
        workers: int = 1,
        progress: ProgressFn | None = None,
        budget: float = 1.0,
    ) -> None:
        self.models = list(models)
        self.params = list(params)
        self.workers = int(workers)
        self.progress = progress
        self.budget = max(float(budget), 1.0)
        self.sizes = [measured_vector(m.record).size for m in self.models]
        self.offsets = np.concatenate([[0], np.cumsum(self.sizes)]).astype(int)
        #: Model evaluations so far [-].
        self.evaluations = 0
        #: Calls (batches of parameter vectors) so far [-].
        self.calls = 0
        self._pool: Any = None

    def __enter__(self) -> Evaluator:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close(terminate=kind is not None)

    def close(self, terminate: bool = False) -> None:
        """End the pool (terminate its workers after an error or an interruption)."""
        if self._pool is not None:
            if terminate:
                self._pool.terminate()
            else:
                self._pool.close()
            self._pool.join()
            self._pool = None

    @property
    def size(self) -> int:
        """Length of a model vector [-]."""
        return int(self.offsets[-1])

    def _count(self, n: int) -> None:
        self.evaluations += n
        if self.progress is not None:
            self.progress(min(self.evaluations / self.budget, 1.0))

    def __call__(self, xs: FloatArray) -> FloatArray:
        """The model vectors of the parameter vectors ``xs`` (rows), shape (len(xs), size)."""
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        out = np.empty((xs.shape[0], self.size))
        tasks: list[tuple[int, int, int, RecordModel, dict[str, float]]] = []
        self.calls += 1
        copies: list[tuple[int, list[int]]] = []  # (record, row of each vector's design)
        for r, model in enumerate(self.models):
            # one run per distinct design of this record: a key that cannot act on it
            # (acts_on) leaves its design unchanged, so its columns come out exactly 0
            seen: dict[tuple[tuple[str, float], ...], int] = {}
            rows = []
            for x in xs:
                design = record_values(self.params, x, model.record)
                rows.append(seen.setdefault(tuple(sorted(design.items())), len(seen)))
            designs = [dict(items) for items in seen]
            copies.append((r, rows))
            first = [rows.index(j) for j in range(len(designs))]
            cols = slice(self.offsets[r], self.offsets[r + 1])
            if model.batchable and len(designs) >= _batch_min(model):
                out[first, cols] = predict_batch(model, designs)
                self._count(len(designs))
            elif model.record.kind == "torque_speed":
                points = model.record.x.size
                tasks += [
                    (r, first[j], k, model, d) for j, d in enumerate(designs) for k in range(points)
                ]
            else:
                tasks += [(r, first[j], -1, model, d) for j, d in enumerate(designs)]
        for r, i, k, values in self._run(tasks):
            start = self.offsets[r]
            if k < 0:
                out[i, start : self.offsets[r + 1]] = values
            else:
                points = self.models[r].record.x.size
                out[i, start + k : self.offsets[r + 1] : points] = values
            self._count(1)
        for r, rows in copies:
            cols = slice(self.offsets[r], self.offsets[r + 1])
            first = [rows.index(j) for j in rows]
            out[:, cols] = out[first, cols]
        return out

    def _run(self, tasks: list[Any]) -> Any:
        if self.workers <= 1 or len(tasks) <= 1:
            return map(_task, tasks)
        if self._pool is None:
            from rotcyl.studies.map.point import START_METHOD

            self._pool = multiprocessing.get_context(START_METHOD).Pool(
                processes=self.workers, initializer=_start_worker
            )
        return self._pool.imap_unordered(_task, tasks)


def model_noise(models: Sequence[RecordModel]) -> float:
    """The relative noise ε of the noisiest record's model [-]: ``simulation.rtol`` of a
    time record, :data:`STEADY_TOL` / 10 (where successive revolutions agree) of a
    steady-cycle record."""
    noise = 1e-12
    for m in models:
        steady = m.record.kind in ("torque_speed", "indicator")
        noise = max(noise, STEADY_TOL / 10.0 if steady else m.config.simulation.rtol)
    return noise


def difference_step(models: Sequence[RecordModel]) -> float:
    """The relative step of the central differences, ε^(1/3) (:func:`model_noise`) [-]."""
    return float(np.cbrt(model_noise(models)))


def jacobian(
    evaluate: Evaluator,
    x: FloatArray,
    params: Sequence[FitParameter],
    step: float,
    free: Sequence[bool] | None = None,
) -> FloatArray:
    """d(model vector)/dx at ``x`` by central differences, shape (size, len(x)).

    The step of parameter i is ``step * max(|x_i|, scale_i * 1e-3)``, moved to one side
    where the other would cross a bound. Columns of parameters not ``free`` are zero.
    """
    x = np.asarray(x, dtype=float)
    p = x.size
    free = [True] * p if free is None else list(free)
    rows: list[FloatArray] = []
    plan = []
    for i, par in enumerate(params):
        if not free[i]:
            continue
        h = step * max(abs(x[i]), par.scale * 1e-3)
        up, down = bool(x[i] + h <= par.upper), bool(x[i] - h >= par.lower)
        if not up and not down:
            h = 0.5 * min(par.upper - x[i], x[i] - par.lower)
            up = down = h > 0.0
        hi_x, lo_x = x.copy(), x.copy()
        hi_x[i] += h
        lo_x[i] -= h
        hi_row = len(rows) if up else -1  # -1: the base point x itself
        rows += [hi_x] if up else []
        lo_row = len(rows) if down else -1
        rows += [lo_x] if down else []
        plan.append((i, hi_row, lo_row, (int(up) + int(down)) * h))
    if any(-1 in (hi, lo) for _, hi, lo, _ in plan):
        rows.append(x)
    jac = np.zeros((evaluate.size, p))
    if not rows:
        return jac
    values = evaluate(np.array(rows))
    for i, hi_row, lo_row, span in plan:
        if span > 0.0 and math.isfinite(span):
            jac[:, i] = (values[hi_row] - values[lo_row]) / span
    return jac
