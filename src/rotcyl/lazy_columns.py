"""Columns of a run computed when read: a Mapping that keeps its inputs, not every column.

A rigid run integrates five arrays (t, phi, omega and the two energy integrals; with
friction also phi'' and the reactions); its ~30 other columns (kinematics, energies,
shaking, reactions) are each a function of the same sample of those. :class:`LazyColumns`
keeps the integrated arrays and computes a derived column the first time it is read, in
blocks of samples, with the same formulas the eager code runs (so bit for bit the same
numbers), and keeps it (``run["x"]`` twice is one computation and one array).

Memory against time, for ``n`` samples (one column is ``8 n`` bytes):

* a run holds its inputs (5 columns for a frictionless rigid run, instead of 35) plus the
  columns read so far;
* reading one derived column runs its *group* (the formulas it comes out of: the block's
  energies, the mechanism's kinematics, the shaking force, the reactions) over the run once,
  keeping only that column: 0.03 to 0.35 s for 600 000 samples;
* :meth:`LazyColumns.compute` (several columns in one pass per group, not kept),
  :meth:`LazyColumns.blocks` (every column a block of samples at a time: the CSV writer,
  the finiteness check) and :func:`column_part` (a range of samples) read without keeping;
* ``values()`` and ``items()`` (a reader of every column) compute the missing columns in one
  pass and keep them all: the eager memory, at the eager cost;
* inside ``with columns.transient():`` (each figure of ``rotcyl simulate``) a column read is
  dropped at the end of the block.

All of the above is for a long run. A *short* run (at most :data:`SHORT_RUN_VALUES`
values in all, e.g. 20 001 samples of 35 columns: 5.6 MB) computes every column together
the first time any derived column is needed and keeps them: its finiteness check, its
summary, its CSV and a user's reads then share one computation instead of paying a pass
each.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, ItemsView, Iterator, Mapping, Sequence, ValuesView
from dataclasses import dataclass

import numpy as np

from rotcyl.arrays import FloatArray

#: Values (samples x columns) of a short run at most [-] (32 MB): one whose columns are
#: all computed together on first need and kept (:class:`LazyColumns`, ``keep_values``).
SHORT_RUN_VALUES = 1 << 22
#: Samples a short run's columns are computed in as one block at most [-]: its formulas'
#: ~110 temporaries of 32 768 samples are 29 MB for an instant, and one block instead of
#: a few saves their per-call overhead and the copies into the columns (20 001 samples:
#: ~2 ms of the ~10 ms). Longer runs and the other reads use the ``chunk`` of the columns.
SHORT_RUN_BLOCK = 1 << 15

#: A group's formulas: block inputs by name -> columns by name (sample by sample).
GroupFn = Callable[..., Mapping[str, FloatArray]]


@dataclass(frozen=True)
class ColumnGroup:
    """Columns that come out of one sample-by-sample computation.

    Attributes
    ----------
    names : tuple of str
        The columns it provides (it may return more; only these are taken from it).
    fn : callable
        ``fn(**block)`` -> columns of the block's length, from blocks of the inputs.
    """

    names: tuple[str, ...]
    fn: GroupFn


class LazyColumns(Mapping[str, FloatArray]):
    """Columns by name, the derived ones computed on first read (module docstring).

    Parameters
    ----------
    order : sequence of str
        Every column name, in the run's (``timeseries.csv``) order.
    stored : mapping of str to ndarray
        The columns held from the start (the integrated ones), each of ``n`` samples.
    inputs : mapping of str to ndarray
        The arrays the groups are computed from (blocks of them are passed by name).
    groups : sequence of ColumnGroup
        The formulas of every other column of ``order``.
    chunk : int
        Samples per block [-].
    keep_values : int
        A run of at most this many values in all (samples x columns) is *short*: the first
        read of any derived column computes every column (one pass per group) and keeps
        them all, so that a short run's columns are computed once whatever reads them
        (its finiteness check, summary, CSV and figures); 0 keeps only what is read.
    together : callable, optional
        ``fn(**block)`` -> every group's columns at once (the same numbers as the groups',
        sharing what they have in common), used by :meth:`fill`.
    """

    def __init__(
        self,
        order: Sequence[str],
        stored: Mapping[str, FloatArray],
        inputs: Mapping[str, FloatArray],
        groups: Sequence[ColumnGroup],
        chunk: int,
        keep_values: int = 0,
        together: GroupFn | None = None,
    ) -> None:
        self._order = tuple(order)
        self._stored = dict(stored)
        self._inputs = {k: np.asarray(v) for k, v in inputs.items()}
        self._group_of: dict[str, ColumnGroup] = {}
        for group in groups:
            for name in group.names:
                self._group_of.setdefault(name, group)
        self._chunk = max(1, int(chunk))
        self._cache: dict[str, FloatArray] = {}
        sizes = {np.shape(v) for v in (*self._stored.values(), *self._inputs.values())}
        if len(sizes) != 1 or len(next(iter(sizes))) != 1:
            raise ValueError(f"inputs must be 1-D of one length, not {sorted(sizes)}")
        self._n = next(iter(sizes))[0]
        missing = [c for c in self._order if c not in self._stored and c not in self._group_of]
        if missing:
            raise ValueError(f"no formula for columns {missing}")
        self._short = self._n * len(self._order) <= keep_values
        self._together = together

    # ------------------------------------------------------------------ Mapping

    def __getitem__(self, name: str) -> FloatArray:
        held = self.held(name)
        if held is not None:
            return held
        if name not in self._group_of:
            raise KeyError(name)
        if self._short:
            return self.fill()[name]
        value = self._pass(self._group_of[name], (name,), 0, self._n)[name]
        self._cache[name] = value
        return value

    def __iter__(self) -> Iterator[str]:
        return iter(self._order)

    def __len__(self) -> int:
        return len(self._order)

    def __contains__(self, name: object) -> bool:
        return name in self._stored or name in self._group_of

    def values(self) -> ValuesView[FloatArray]:
        """Every column (the missing ones computed in one pass per group and kept)."""
        return self.fill().values()

    def items(self) -> ItemsView[str, FloatArray]:
        """Every (name, column) (the missing ones computed in one pass and kept)."""
        return self.fill().items()

    def __reduce__(self) -> tuple[type, tuple[dict[str, FloatArray]]]:
        """Pickled (and deep-copied) as the plain dict of every column (the formulas are
        closures over the run's model): an unpickled run holds its columns eagerly."""
        return (dict, (self.fill(),))

    def __repr__(self) -> str:
        return (
            f"LazyColumns({len(self._order)} columns of {self._n} samples, "
            f"{len(self._stored) + len(self._cache)} held)"
        )

    # ------------------------------------------------------------------ reading

    @property
    def n(self) -> int:
        """Samples of every column [-]."""
        return self._n

    @property
    def short(self) -> bool:
        """A short run: every column is computed together on first need and kept."""
        return self._short

    def held(self, name: str) -> FloatArray | None:
        """The column if it is held (stored from the start, or computed and kept), else None."""
        if name in self._stored:
            return self._stored[name]
        return self._cache.get(name)

    def fill(self) -> dict[str, FloatArray]:
        """Compute and keep every missing column; all columns by name, in order."""
        missing = [c for c in self._order if self.held(c) is None]
        chunk = max(self._chunk, SHORT_RUN_BLOCK) if self._short else self._chunk
        if missing and self._together is not None:
            every = ColumnGroup(tuple(missing), self._together)
            self._cache.update(self._pass(every, tuple(missing), 0, self._n, chunk))
        elif missing:
            self._cache.update(self._compute(missing, 0, self._n))
        return {c: self._stored[c] if c in self._stored else self._cache[c] for c in self._order}

    def compute(
        self, names: Sequence[str], start: int = 0, stop: int | None = None
    ) -> dict[str, FloatArray]:
        """``names`` over samples ``start:stop``, one pass per group, nothing kept.

        A held column is returned as it is (sliced for a part of the run); a short run's
        columns are all computed and kept first (:attr:`short`).
        """
        stop = self._n if stop is None else min(int(stop), self._n)
        start = max(0, min(int(start), stop))
        if self._short:
            self.fill()
        return self._compute(names, start, stop)

    def _compute(self, names: Sequence[str], start: int, stop: int) -> dict[str, FloatArray]:
        out: dict[str, FloatArray] = {}
        pending: dict[int, tuple[ColumnGroup, list[str]]] = {}
        for name in names:
            held = self.held(name)
            if held is not None:
                out[name] = held if (start, stop) == (0, self._n) else held[start:stop]
            elif name in self._group_of:
                group = self._group_of[name]
                pending.setdefault(id(group), (group, []))[1].append(name)
            else:
                raise KeyError(name)
        for group, wanted in pending.values():
            out.update(self._pass(group, tuple(wanted), start, stop))
        return {name: out[name] for name in names}

    def blocks(self, names: Sequence[str], chunk: int | None = None) -> Iterator[dict[str, FloatArray]]:
        """``names`` a block of samples at a time (every group once per block), nothing kept."""
        chunk = self._chunk if chunk is None else max(1, int(chunk))
        if self._short:
            self.fill()
        for start in range(0, self._n, chunk):
            yield self._block(names, start, min(start + chunk, self._n))

    def groups_of(self, names: Sequence[str]) -> list[list[str]]:
        """``names`` split into the held ones (one list each) and those of each group."""
        held = [[n] for n in names if self.held(n) is not None]
        by_group: dict[int, list[str]] = {}
        for n in names:
            if self.held(n) is None:
                by_group.setdefault(id(self._group_of[n]), []).append(n)
        return held + list(by_group.values())

    @contextlib.contextmanager
    def transient(self) -> Iterator[None]:
        """Columns first computed inside the ``with`` block are dropped at its end (those
        held before it stay): a figure reads what it draws without keeping it."""
        if self._short:  # a short run keeps its columns
            yield
            return
        before = set(self._cache)
        try:
            yield
        finally:
            for name in [k for k in self._cache if k not in before]:
                del self._cache[name]

    # ------------------------------------------------------------------ computing

    def _block(self, names: Sequence[str], start: int, stop: int) -> dict[str, FloatArray]:
        block = {k: a[start:stop] for k, a in self._inputs.items()}
        results: dict[int, Mapping[str, FloatArray]] = {}
        out: dict[str, FloatArray] = {}
        for name in names:
            held = self.held(name)
            if held is not None:
                out[name] = held[start:stop]
                continue
            group = self._group_of[name]
            if id(group) not in results:
                results[id(group)] = group.fn(**block)
            out[name] = results[id(group)][name]
        return out

    def _pass(
        self, group: ColumnGroup, names: tuple[str, ...], start: int, stop: int,
        chunk: int | None = None,
    ) -> dict[str, FloatArray]:
        chunk = self._chunk if chunk is None else chunk
        out: dict[str, FloatArray] = {}
        if stop - start <= chunk:  # one block: its own fresh columns kept, not copied
            result = group.fn(**{k: a[start:stop] for k, a in self._inputs.items()})
            taken: set[int] = {id(a) for a in self._inputs.values()}
            for name in names:
                value = result[name]
                if (isinstance(value, np.ndarray) and value.base is None
                        and value.shape == (stop - start,) and value.dtype == np.float64
                        and id(value) not in taken):
                    out[name] = value
                    taken.add(id(value))
                else:
                    out[name] = np.empty(stop - start, dtype=np.result_type(value, np.float64))
                    out[name][:] = value
            return out
        for s in range(start, stop, chunk):
            e = min(s + chunk, stop)
            result = group.fn(**{k: a[s:e] for k, a in self._inputs.items()})
            for name in names:
                value = result[name]
                if name not in out:
                    out[name] = np.empty(stop - start, dtype=np.result_type(value, np.float64))
                out[name][s - start : e - start] = value
        if start == stop:
            out = {name: np.empty(0) for name in names}
        return out


def transient(columns: Mapping[str, FloatArray]) -> contextlib.AbstractContextManager[None]:
    """:meth:`LazyColumns.transient` of lazy columns; nothing for held ones."""
    if isinstance(columns, LazyColumns):
        return columns.transient()
    return contextlib.nullcontext()


def column_part(columns: Mapping[str, FloatArray], name: str, start: int = 0,
                stop: int | None = None) -> FloatArray:
    """Samples ``start:stop`` of column ``name``, without keeping a lazily computed column."""
    if isinstance(columns, LazyColumns):
        return columns.compute([name], start, stop)[name]
    return np.asarray(columns[name])[start:stop]


def column_blocks(
    columns: Mapping[str, FloatArray], names: Sequence[str], chunk: int | None = None
) -> Iterator[dict[str, FloatArray]]:
    """``names`` in blocks of samples (lazy columns: computed a block at a time, not kept;
    held arrays: the whole arrays as one block unless ``chunk`` is given)."""
    if isinstance(columns, LazyColumns):
        yield from columns.blocks(names, chunk)
        return
    arrays = {n: columns[n] for n in names}
    n = len(next(iter(arrays.values()))) if arrays else 0
    step = n if chunk is None else max(1, int(chunk))
    for start in range(0, max(n, 1), max(step, 1)):
        yield {k: v[start : start + step] for k, v in arrays.items()}
