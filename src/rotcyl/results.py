"""Simulation results, signal metrics and the atomic writers of CSV and JSON files.

Each file is written to a temporary file in its folder and renamed into place, so a
failed write leaves nothing half-written; output folders as a whole are built by
:mod:`rotcyl.output.folder`.

Longer than 400 lines: :class:`SimulationResult`, the :class:`Saveable`, :class:`Run` and
:class:`Outcome` objects that wrap it and the atomic writers their ``write_into`` methods
call are the one result contract every model and study returns through.
"""

from __future__ import annotations

import cmath
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.columns import unit_of
from rotcyl.lazy_columns import LazyColumns, column_blocks
from rotcyl.parameters import EngineConfig

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

    from rotcyl.studies.animation import Animation


#: Columns every timeseries.csv starts with, in this order (docs/conventions.md, section 7).
BASE_COLUMNS: tuple[str, ...] = (
    "t",
    "phi_block",
    "omega_block",
    "alpha_block",
    "phi_crank",
    "omega_crank",
    "omega_out1",
    "omega_out2",
    "piston_s",
    "piston_x",
    "piston_z",
    "piston_vx",
    "piston_vz",
    "energy_kinetic",
    "energy_potential",
    "energy_dissipated",
    "work_external",
)


class OutputError(OSError):
    """An output folder or file that cannot be written (a user error, exit code 2)."""


@dataclass(frozen=True)
class SimulationResult:
    """One simulation run, sampled on a uniform time grid.

    Attributes
    ----------
    model : str
        ``"rigid"`` or ``"mbs"``.
    config : EngineConfig
        The resolved configuration that produced it.
    t : ndarray
        Sample times [s].
    columns : dict of str to ndarray, or LazyColumns
        Every :data:`BASE_COLUMNS` entry (SI units, radians), then any extra columns; a
        rigid run's is a :class:`~rotcyl.lazy_columns.LazyColumns` (the derived columns
        computed when read, bit for bit those of the eager code).
    solver : dict
        Solver facts: method, tolerances, number of evaluations or steps, wall time [s].
    constraint_residual : float or None
        Largest position-level constraint violation [m] of models that carry constraints.
    """

    model: str
    config: EngineConfig
    t: FloatArray
    columns: Mapping[str, FloatArray]
    solver: dict[str, Any] = field(default_factory=dict)
    constraint_residual: float | None = None

    def __post_init__(self) -> None:
        missing = [c for c in BASE_COLUMNS if c not in self.columns]
        if missing:
            raise ValueError(f"result is missing columns {missing}")
        n = len(self.t)
        if isinstance(self.columns, LazyColumns):  # one length by construction
            bad = [] if self.columns.n == n else list(self.columns)
        else:
            bad = [k for k, v in self.columns.items() if np.shape(v) != (n,)]
        if bad:
            raise ValueError(f"columns {bad} do not match the time grid of {n} samples")

    def __getitem__(self, name: str) -> FloatArray:
        return self.columns[name]

    @property
    def column_names(self) -> list[str]:
        """Base columns first, then the model's extra columns."""
        extra = [c for c in self.columns if c not in BASE_COLUMNS]
        return [*BASE_COLUMNS, *extra]

    def _gravity_scale(self) -> float:
        return _gravity_energy(self.config)

    def energy_balance_residual(self) -> float:
        """max |E_kin + E_pot + E_diss - W_ext - E0| over the run, relative.

        E0 is the initial mechanical energy. The scale is the largest of |E0|, the
        kinetic energy, the dissipated energy and |W_ext| over the run, so a start
        from rest (E0 = 0) is still measured relative to the energies that flowed, and
        at least the gravity energy of the sliders over a stroke, g (m_p + m_s)(2r + |e|),
        so that a run in which nearly nothing moves is not measured against round-off.
        """
        names = ("energy_kinetic", "energy_potential", "energy_dissipated", "work_external")
        # sample by sample, then maxima (NaN propagates as np.max's): equal in blocks (lazy
        # columns) or over whole columns
        e0 = None
        peaks: list[list[float]] = [[], [], [], []]  # |total - e0|, E_kin, E_diss, W_ext
        for c in column_blocks(self.columns, names):
            total = (
                c["energy_kinetic"]
                + c["energy_potential"]
                + c["energy_dissipated"]
                - c["work_external"]
            )
            if e0 is None:
                e0 = total[0]
            for held, values in zip(
                peaks, (total - e0, *(c[k] for k in names if k != "energy_potential")),
                strict=True,
            ):
                held.append(float(np.max(np.abs(values))))
        worst, peak_k, peak_d, peak_w = (float(np.max(v)) for v in peaks)
        scale = max(abs(e0), peak_k, peak_d, peak_w, self._gravity_scale(), 1e-300)
        return float(worst / scale)


def _gravity_energy(config: EngineConfig | None) -> float:
    """g (m_p + m_s)(2r + |e|) [J]: the gravity energy the sliders exchange over a stroke."""
    if config is None:
        return 0.0
    g, m, geo = config.environment, config.mass, config.geometry
    reach = 2.0 * geo.crank_radius + abs(geo.piston_com_offset)
    return abs(g.gravity) * (m.piston_mass + m.aux_stone_mass) * reach


def sample_times(t_end: float, output_dt: float) -> FloatArray:
    """Uniform sample grid 0, dt, 2 dt, ... up to and including ``t_end`` [s]."""
    n = int(np.floor(t_end / output_dt + 1e-9))
    t = output_dt * np.arange(n + 1)
    if t_end - t[-1] > 1e-9 * output_dt:
        t = np.append(t, t_end)
    t[-1] = min(t[-1], t_end)
    return t


def _taylor_terms(reach: float) -> int:
    """Terms of the series of exp(a), |a| <= ``reach`` [-], until a term falls below 1e-17."""
    terms, size = 1, 1.0
    while size >= 1e-17 and terms < 60:
        size *= reach / terms
        terms += 1
    return terms


def _horner_magnitude(moments: list[complex], fc: float) -> Callable[[float], float]:
    """``f -> -|sum_m moments[m] (-2 pi i (f - fc))^m / m!|``, a Horner sum [-]."""

    def neg_mag(f: float) -> float:
        a = -2j * math.pi * (f - fc)
        total = moments[-1]
        for m in range(len(moments) - 2, -1, -1):
            total = moments[m] + a / (m + 1) * total
        return -abs(total)

    return neg_mag


def _windowed_magnitude(
    yw: FloatArray, tt: FloatArray, lo: float, hi: float
) -> Callable[[float], float]:
    """``f -> -|sum yw exp(-2 pi i f tt)|`` for f in [lo, hi] [Hz], cheap to evaluate.

    About the bracket's centre f_c, exp(-2 pi i f t) = exp(-2 pi i f_c t) exp(-2 pi i d tau)
    exp(-2 pi i d t_c) with d = f - f_c and tau = t - t_c; the last factor has modulus 1,
    and the middle one is a Taylor series in a = -2 pi i d tau, |a| <= pi (hi - lo) max|tau|
    (pi/8 for the bracket of dominant_frequency), summed until its terms fall below 1e-17:
    the moments sum(yw exp(-2 pi i f_c t) tau^m) are computed once, and each evaluation is a
    Horner sum of a few terms instead of n complex exponentials (equal to rounding).
    """
    fc = 0.5 * (lo + hi)
    tc = 0.5 * float(tt[-1])
    tau = tt - tc
    reach = math.pi * (hi - lo) * float(np.max(np.abs(tau)))
    if reach > 1.0:  # not the bracket of one padded bin: evaluate directly
        return lambda f: -float(np.abs(np.dot(yw, np.exp(-2j * np.pi * f * tt))))
    z = yw * np.exp(-2j * np.pi * fc * tt)
    terms = _taylor_terms(reach)
    # one power of tau at a time (a long column: no terms x n array), real products (a
    # complex-by-real BLAS product is slow on a busy machine)
    re, im = np.ascontiguousarray(z.real), np.ascontiguousarray(z.imag)
    del z
    power = np.ones_like(tau)
    moments = []
    for m in range(terms):
        if m:
            power *= tau
        moments.append(complex(float(power @ re), float(power @ im)))

    return _horner_magnitude(moments, fc)


#: Zero-padding of the coarse spectrum of :func:`dominant_frequency`: its FFT length is the
#: power of two at or above this many times the samples [-].
SPECTRUM_PADDING = 8
#: Largest FFT buffer of the coarse spectrum [complex values] (2 MB): a longer padded
#: spectrum is taken as more interleaved parts of this length, each folded (below).
SPECTRUM_BUFFER = 1 << 17
#: Samples per block of the window, the twiddles and the refinement's products [-].
SPECTRUM_BLOCK = 1 << 15


def _hann_in_place(y: FloatArray) -> None:
    """``y *= np.hanning(y.size)`` in blocks: numpy's formula 0.5 + 0.5 cos(pi k / (M - 1)),
    k = 1 - M, 3 - M, ..., M - 1 (exact integers), sample by sample, so equal bit for bit
    without the window's whole-length temporaries."""
    n = y.size
    if n < 2:
        y *= 1.0
        return
    big_m = float(n)
    for s in range(0, n, SPECTRUM_BLOCK):
        e = min(s + SPECTRUM_BLOCK, n)
        k = (1.0 - big_m) + 2.0 * np.arange(s, e, dtype=float)
        y[s:e] *= 0.5 + 0.5 * np.cos(np.pi * k / (big_m - 1.0))


def _padded_spectrum_peak(yw: FloatArray, nfft: int) -> int:
    """The bin k, 1 <= k <= nfft / 2, of the largest |rfft(yw, nfft)| (the first of equals).

    The zero-padded transform is taken as ``P`` interleaved transforms of length
    ``L = nfft / P``: bin ``P m + r`` is bin ``m`` of the length-``L`` FFT of
    ``g_r[j] = yw[j] exp(-2 pi i r j / nfft)`` folded modulo ``L`` (the sum of ``g_r`` over
    ``j = i, i + L, ...``; exact, since ``exp(-2 pi i m j / L)`` has period ``L`` in ``j``),
    each done in place in one buffer of ``L`` complex values, so that no array of ``nfft``
    values is ever held. ``P`` is :data:`SPECTRUM_PADDING` while ``L`` >= ``yw.size`` (no
    fold: the bins are those of the one padded FFT, bit for bit), more for a longer signal
    so that ``L`` stays :data:`SPECTRUM_BUFFER` (a 600 000-sample column: 2 MB, not 16 MB,
    and pocketfft's plan and work copy of the same size each); the folded parts' bins agree
    with the one FFT's to rounding, so the largest is the same bin but for a tie within
    rounding (none in the tests' signals and runs, which compare the whole summary).
    """
    from scipy import fft  # lazy: keeps `import rotcyl` light

    n = yw.size
    pad = max(SPECTRUM_PADDING, nfft // SPECTRUM_BUFFER)
    length = nfft // pad
    half = nfft // 2
    block = min(SPECTRUM_BLOCK, length)  # divides ``length``: no block straddles a fold
    buffer = np.empty(length, dtype=complex)
    twiddle = np.empty(min(block, n), dtype=complex)
    best, best_k = -1.0, 1
    folded = length < n
    for r in range(pad):
        scale = -2j * np.pi * r / nfft
        buffer[min(n, length) :] = 0.0
        # folded parts (many): exp(scale j) = exp(scale (j - s)) exp(scale s), one table of
        # a block's exponentials per part (a rounding or two apart: the bins stay those of
        # the one padded FFT); unfolded parts: each sample's exponential, as the one FFT's
        base = np.exp(np.arange(block, dtype=float) * scale) if folded else None
        for s in range(0, n, block):
            e = min(s + block, n)
            w = twiddle[: e - s]
            if base is None:
                np.multiply(np.arange(s, e, dtype=float), scale, out=w)
                np.exp(w, out=w)
            else:
                np.multiply(base[: e - s], cmath.exp(scale * s), out=w)
            w *= yw[s:e]
            o = s % length
            if s < length:
                buffer[o : o + e - s] = w
            else:
                buffer[o : o + e - s] += w
        spectrum = fft.fft(buffer, overwrite_x=True)  # in place: shares ``buffer``
        low, high = (1 if r == 0 else 0), (half - r) // pad  # bins 1 <= pad m + r <= half
        magnitude = np.abs(spectrum[low : high + 1])
        m = int(np.argmax(magnitude))
        value, bin_k = float(magnitude[m]), pad * (low + m) + r
        del spectrum, magnitude
        if value > best or (value == best and bin_k < best_k):
            best, best_k = value, bin_k
    return best_k


def _windowed_magnitude_in_place(
    yw: FloatArray, dt: float, lo: float, hi: float
) -> Callable[[float], float]:
    """:func:`_windowed_magnitude` on the grid ``tt = arange(n) dt``, bit for bit, holding
    three of the signal's sizes: ``yw`` is overwritten (it becomes the real part of ``z``),
    and ``tt``, ``tau`` and ``z`` are only ever a block long (each sample's value is the
    same expression of the same numbers; the dot products are over the whole arrays).
    """
    n = yw.size
    tc = 0.5 * float((n - 1) * dt)
    tau_ends = np.array([0.0, float(n - 1)]) * dt - tc  # tau is monotonic: max at an end
    reach = math.pi * (hi - lo) * float(np.max(np.abs(tau_ends)))
    if reach > 1.0:
        return _windowed_magnitude(yw, np.arange(n) * dt, lo, hi)
    fc = 0.5 * (lo + hi)
    terms = _taylor_terms(reach)
    re, im = yw, np.empty(n)
    for s in range(0, n, SPECTRUM_BLOCK):
        e = min(s + SPECTRUM_BLOCK, n)
        z = re[s:e] * np.exp(-2j * np.pi * fc * (np.arange(s, e) * dt))
        im[s:e] = z.imag
        re[s:e] = z.real
    power = np.ones(n)
    moments = []
    for m in range(terms):
        if m:
            for s in range(0, n, SPECTRUM_BLOCK):
                e = min(s + SPECTRUM_BLOCK, n)
                power[s:e] *= np.arange(s, e) * dt - tc
        moments.append(complex(float(power @ re), float(power @ im)))
    del power, im

    return _horner_magnitude(moments, fc)


def _flat(x: FloatArray) -> bool:
    """Fewer than 4 samples, or a peak-to-peak of at most 1e-9 of the largest |x|."""
    if x.size < 4:
        return True
    low, high = float(np.min(x)), float(np.max(x))
    peak = max(abs(low), abs(high))
    return float(np.ptp(x)) <= 1e-9 * max(peak, 1e-300)


def _centred_frequency(yw: FloatArray, dt: float) -> float:
    """:func:`dominant_frequency` of ``yw`` = x - mean(x) on the step ``dt`` [s]; ``yw`` is
    used up (windowed and overwritten in place)."""
    n = yw.size
    _hann_in_place(yw)
    nfft = 1 << int(math.ceil(math.log2(SPECTRUM_PADDING * n)))
    k = _padded_spectrum_peak(yw, nfft)
    df = 1.0 / (nfft * dt)
    lo, hi = max(k * df - df, 0.0), k * df + df
    neg_mag = _windowed_magnitude_in_place(yw, dt, lo, hi)

    from scipy.optimize import minimize_scalar  # lazy: keeps `import rotcyl` light

    best = minimize_scalar(
        neg_mag, bounds=(lo, hi), method="bounded", options={"xatol": 1e-9 * max(hi, 1.0)}
    )
    return float(best.x)


def dominant_frequency(t: FloatArray, x: FloatArray) -> float:
    """Dominant frequency of a uniformly sampled signal with its mean removed [Hz].

    A Hann-windowed FFT zero-padded to :data:`SPECTRUM_PADDING` times the samples finds the
    peak (computed in interleaved parts, :func:`_padded_spectrum_peak`, so a long column
    needs a few of its own sizes of memory); the peak of the windowed discrete Fourier
    transform is then refined continuously between the neighbouring bins.
    Returns 0 for a constant signal.
    """
    x = np.asarray(x, dtype=float)
    if _flat(x):
        return 0.0
    return _centred_frequency(x - x.mean(), float(t[1] - t[0]))


def signal_metrics(t: FloatArray, x: FloatArray) -> dict[str, float]:
    """mean, min, max, amplitude (half of peak-to-peak) and dominant frequency [Hz].

    :func:`signal_metrics_consuming` of a copy of ``x`` (the copy is the one column the
    mean-removed signal takes anyway).
    """
    return signal_metrics_consuming(t, np.array(x, dtype=float))


def signal_metrics_consuming(t: FloatArray, x: FloatArray) -> dict[str, float]:
    """mean, min, max, amplitude (half of peak-to-peak) and dominant frequency [Hz] of a
    float64 column the caller gives up: its memory becomes the windowed signal (no copy;
    a summary of a long run holds one column and the spectrum's few buffers at a time)."""
    metrics = {
        "mean": float(np.mean(x)),
        "min": float(np.min(x)),
        "max": float(np.max(x)),
        "amplitude": float(0.5 * np.ptp(x)),
        "frequency_hz": 0.0,
    }
    if not _flat(x):
        x -= x.mean()
        metrics["frequency_hz"] = _centred_frequency(x, float(t[1] - t[0]))
    return metrics


def version() -> str:
    """The installed rotcyl version."""
    from importlib import metadata  # 35 ms of start-up: paid when a result is summarised

    try:
        return metadata.version("rotcyl")
    except metadata.PackageNotFoundError:  # pragma: no cover - source tree without install
        return "0+unknown"


def summary(result: SimulationResult, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The summary.json document of one run (docs/conventions.md, section 7)."""
    out: dict[str, Any] = {
        "rotcyl_version": version(),
        "model": result.model,
        "parameters": result.config.to_dict(),
        "signals": signals(result),
        "energy_balance_residual": result.energy_balance_residual(),
        "constraint_residual": result.constraint_residual
        if result.constraint_residual is not None
        else 0.0,
        "solver": result.solver,
    }
    losses = _friction_losses(result)
    if losses:
        out["friction_losses"] = losses
    if extra:
        out.update(extra)
    return out


#: Derived columns a summary of lazy columns computes in one pass of their group [-]: each
#: is a column of memory while it waits for its metrics; fewer passes cost more time.
SUMMARY_COLUMNS_PER_PASS = 2


def signals(result: SimulationResult) -> dict[str, dict[str, float]]:
    """summary.json's ``signals``: :func:`signal_metrics` of every column but ``t``.

    Lazy columns (a rigid run) are summarised without ever holding them all: held columns
    as they are, the others computed :data:`SUMMARY_COLUMNS_PER_PASS` at a time in a pass
    of their group and used up by :func:`signal_metrics_consuming` (the same numbers).
    """
    names = [n for n in result.column_names if n != "t"]
    columns = result.columns
    if not isinstance(columns, LazyColumns):
        return {name: signal_metrics(result.t, columns[name]) for name in names}
    out: dict[str, dict[str, float]] = {}
    for group in columns.groups_of(names):
        for i in range(0, len(group), SUMMARY_COLUMNS_PER_PASS):
            part = group[i : i + SUMMARY_COLUMNS_PER_PASS]
            held = columns.held(part[0]) if len(part) == 1 else None
            if held is not None:
                out[part[0]] = signal_metrics(result.t, held)
                continue
            computed = columns.compute(part)
            for name in part:
                out[name] = signal_metrics_consuming(result.t, computed.pop(name))
    return {name: out[name] for name in names}


def _friction_losses(result: SimulationResult) -> dict[str, Any]:
    """Each friction couple's energy over the run [J] and share of the total [-], if any."""
    prefix = "power_loss_"
    names = [n for n in result.column_names if n.startswith(prefix)]
    if not names:
        return {}
    t = result.t
    energy = {
        n[len(prefix) :]: float(
            np.sum(0.5 * (result.columns[n][1:] + result.columns[n][:-1]) * np.diff(t))
        )
        for n in names
    }
    total = sum(energy.values())
    return {
        "energy_j": energy,
        "share": {k: (v / total if total > 0.0 else 0.0) for k, v in energy.items()},
        "total_j": total,
        "method": "trapezoidal rule over the samples of power_loss_<couple>",
    }


def _json_safe(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_text_atomic(path: Path, text: str | Iterable[str]) -> None:
    """Write a text file via a temporary file in the same folder, then rename.

    ``text`` is the whole text, or an iterable of its pieces written as they come (a
    long table is then never held in memory as one string).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            if isinstance(text, str):
                fh.write(text)
            else:
                fh.writelines(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    """Write a JSON document atomically (non-finite floats become null)."""
    write_text_atomic(path, json.dumps(_json_safe(data), indent=2) + "\n")


#: Samples formatted per piece of a streamed timeseries.csv [-].
CSV_ROWS_PER_PIECE = 4096


def timeseries_pieces(result: SimulationResult) -> Iterator[str]:
    """The timeseries.csv text in pieces: the header row, then blocks of sample rows.

    Every value is ``repr(float)``: the shortest text that reads back to the same double.
    """
    names = result.column_names
    yield ",".join(names) + "\n"
    # lazy columns: every column computed a piece at a time, never held whole
    for piece in column_blocks(result.columns, names, CSV_ROWS_PER_PIECE):
        block = np.column_stack([piece[n] for n in names])
        yield "".join(",".join(map(repr, row)) + "\n" for row in block.tolist())


def timeseries_csv(result: SimulationResult) -> str:
    """The timeseries.csv text: a header row, then one row per sample."""
    return "".join(timeseries_pieces(result))


def write_timeseries(path: Path, result: SimulationResult) -> None:
    """Write timeseries.csv atomically, streamed in pieces (:func:`timeseries_pieces`)."""
    write_text_atomic(path, timeseries_pieces(result))


def read_timeseries(path: Path) -> dict[str, FloatArray]:
    """Read a timeseries.csv back into columns."""
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


class Saveable:
    """What every result object shares: ``save(folder)`` under the output-folder rules.

    A subclass has a ``config`` (the resolved :class:`EngineConfig`) and a
    ``write_into(folder)`` that writes its files into an existing folder without
    computing anything again.
    """

    config: EngineConfig

    def write_into(self, folder: Path, figures: bool = True) -> None:  # pragma: no cover
        """Write the result's files into the existing ``folder`` (``figures`` False: no
        ``.png``, every other file the same)."""
        raise NotImplementedError

    def save(
        self,
        folder: str | os.PathLike[str],
        overwrite: bool = False,
        figures: bool = True,
        **options: Any,
    ) -> Path:
        """Write the files the command line writes for this result into ``folder``.

        The folder must be new or empty, or an earlier rotcyl output with ``overwrite``
        (the rules of :mod:`rotcyl.output.folder`); it also gets ``rotcyl.json`` and the resolved
        ``config.toml``. ``figures=False`` (``--no-figures``) draws no figure: no ``.png``
        is written, every CSV and JSON file is the same, and report.html says so.
        ``options`` go to the result's ``write_into`` (a run's ``format``).

        Returns
        -------
        Path
            The folder, absolute.

        Raises
        ------
        OutputError
            A folder rotcyl may not write (one line).
        """
        from rotcyl.output.folder import output_folder, plan_output, write_config_toml

        plan = plan_output(
            folder,
            overwrite=overwrite,
            option="folder",
            argv=("rotcyl.api", type(self).__name__),
            figures=figures,
        )
        with output_folder(plan) as tmp:
            self.write_into(tmp, figures=figures, **options)
            write_config_toml(tmp, self.config)
        return plan.target


@dataclass(frozen=True)
class Outcome:
    """How a run ended.

    Attributes
    ----------
    stalled : bool
        The engine stopped (or never started) under its load.
    stall_time : float or None
        When it stalled [s].
    stall_reason : str or None
        Why, in one line.
    depleted : bool
        The tank ran down to the regulator pressure (runs with ``[tank]``).
    """

    stalled: bool = False
    stall_time: float | None = None
    stall_reason: str | None = None
    depleted: bool = False


@dataclass(frozen=True)
class Run(Saveable):
    """One simulation run.

    Attributes
    ----------
    result : SimulationResult
        The sampled columns and solver facts.
    summary : dict
        The ``summary.json`` document.
    outcome : Outcome
        Stall and depletion.
    """

    result: SimulationResult
    summary: dict[str, Any] = field(repr=False)
    outcome: Outcome = Outcome()

    # ------------------------------------------------------------------ the data

    @property
    def model(self) -> str:
        """``rigid``, ``mbs``, ``elastic``, ``rigid-pneumatic`` or ``elastic-pneumatic``."""
        return self.result.model

    @property
    def config(self) -> EngineConfig:
        """The resolved configuration of the run."""
        return self.result.config

    @property
    def t(self) -> FloatArray:
        """Sample times [s]."""
        return self.result.t

    @property
    def column_names(self) -> list[str]:
        """The columns, in ``timeseries.csv`` order."""
        return self.result.column_names

    @property
    def units(self) -> dict[str, str]:
        """The SI unit of every column (``"-"`` for a fraction)."""
        return {name: unit_of(name) for name in self.column_names}

    def __getitem__(self, name: str) -> FloatArray:
        try:
            return self.result.columns[name]
        except KeyError:
            raise KeyError(
                f"column {name!r} is not in this {self.model} run: allowed are "
                + ", ".join(self.column_names)
            ) from None

    def energy_balance_residual(self) -> float:
        """See :meth:`SimulationResult.energy_balance_residual`."""
        return self.result.energy_balance_residual()

    def to_pandas(self) -> pandas.DataFrame:
        """The columns as a DataFrame indexed by ``t`` [s] (units in :attr:`units`)."""
        import pandas as pd

        columns = self.result.columns
        names = [n for n in self.column_names if n != "t"]
        # lazy columns: one pass per group, not kept (the frame holds its own copy)
        got = columns.compute(names) if isinstance(columns, LazyColumns) else columns
        data = {n: np.asarray(got[n]) for n in names}
        frame = pd.DataFrame(data, index=pd.Index(np.asarray(self.t), name="t"))
        frame.attrs["units"] = self.units
        frame.attrs["model"] = self.model
        return frame

    # ------------------------------------------------------------------ the views

    def plot(self, *columns: str) -> Figure:
        """A figure of ``columns`` against time (default: the block speed); no pyplot state."""
        from rotcyl.output.plotting import plot_columns

        names = list(columns) or ["omega_block"]
        for name in names:
            self[name]  # noqa: B018 - a clear KeyError for an unknown column
        return plot_columns(self.result, names)

    def animate(
        self,
        speed: float = 1.0,
        fps: int = 25,
        start: float | None = None,
        end: float | None = None,
    ) -> Animation:
        """The mechanism moving through this run: an ``Animation`` (see
        :func:`rotcyl.animate`); a notebook shows it inline, ``.save("run.gif")`` writes it.

        ``speed`` is the real-time factor (simulated seconds per animation second [-]),
        ``fps`` the frame rate [1/s], ``start`` and ``end`` the window [s].
        """
        from rotcyl.studies.animation import run_animation

        return run_animation(self.result, speed=speed, fps=fps, start=start, end=end)

    def export(
        self, path: str | os.PathLike[str], format: str | None = None, overwrite: bool = False
    ) -> Path:
        """Write the time series to one file: csv, parquet, netcdf (.nc) or mat (MATLAB).

        ``format`` defaults to the one ``path``'s suffix names; an existing file is replaced
        only with ``overwrite`` (:mod:`rotcyl.export.formats`: units and the config in it).
        """
        from rotcyl.export.formats import export_run

        return export_run(self.result, path, format, overwrite)

    def write_into(self, folder: Path, figures: bool = True, format: str = "csv") -> None:
        """Write ``timeseries.csv``, ``summary.json`` and ``figures/`` (the files of
        ``rotcyl simulate``) into an existing folder (``figures`` False: no ``figures/``).

        ``format`` (``csv``, ``parquet``, ``netcdf``, ``mat``) writes the time series as
        ``timeseries.csv`` (the default), ``.parquet``, ``.nc`` or ``.mat`` instead.
        """
        if format != "csv":
            from rotcyl.export.formats import timeseries_name, write_timeseries_as

            write_timeseries_as(folder / timeseries_name(format), self.result, format)
        else:
            write_timeseries(folder / "timeseries.csv", self.result)
        write_json(folder / "summary.json", self.summary)
        if not figures:
            return
        from rotcyl.output import air_figures, plotting

        plotting.write_run_figures(self.result, folder / "figures")
        if self.config.pneumatics is not None:
            air_figures.write_pneumatic_figures(self.result, folder / "figures")
