"""The modes.json document and the CSV text of ``rotcyl modes``."""

from __future__ import annotations

import cmath
import csv
import io
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.studies.modes.campbell import CampbellDiagram
    from rotcyl.studies.modes.floquet import FloquetResult
    from rotcyl.studies.modes.modal import ModalAnalysis


def _csv(rows: Sequence[Sequence[object]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    for row in rows:
        writer.writerow([repr(float(v)) if isinstance(v, float) else v for v in row])
    return buf.getvalue()


def _floquet_document(floquet: FloquetResult | None) -> dict[str, Any] | None:
    """modes.json's ``floquet``: the reference motion and the numerics of the monodromy."""
    if floquet is None:
        return None
    return {
        "reference": (
            "phi = phi0 + speed t exactly, springs in their steady periodic deflection at "
            "that speed, block carried by the angle-dependent torque this motion needs"
            if math.isfinite(floquet.period)
            else "rest at initial.phi_block, zero deflections (speed 0: no period)"
        ),
        "period_s": floquet.period if math.isfinite(floquet.period) else None,
        "magnus_steps_per_revolution": floquet.steps,
        "exponent_change_last_refinement_per_s": floquet.error,
        "rtol": floquet.rtol,
        "homotopy_steps": floquet.homotopy_steps,
        "reference_angles": floquet.reference_angles,
        "reference_residual": floquet.reference_residual,
    }


def modes_document(analysis: ModalAnalysis, diagram: CampbellDiagram) -> dict[str, Any]:
    """The modes.json document."""
    return {
        "speed_rad_s": analysis.speed,
        "speed_rpm": analysis.speed * 60 / (2 * math.pi),
        "linearisation": (
            "deflection coordinates about steady rotation (phi' = speed, deflections 0); "
            "coefficients averaged over one revolution; band_hz = frozen-angle range"
        ),
        "frequencies": (
            "frequency_hz, damped_frequency_hz, damping_ratio, stable: Floquet analysis of "
            "the periodic linearisation about the steady periodic motion at constant speed "
            "(monodromy matrix over one revolution; see floquet); averaged_*: the "
            "revolution-averaged approximation; campbell: averaged"
            if analysis.floquet is not None
            else "averaged only (floquet=False): frequency_hz = averaged_frequency_hz"
        ),
        "floquet": _floquet_document(analysis.floquet),
        "coordinates": list(analysis.coordinates),
        "modes": [
            {
                "mode": m.number,
                "spring": m.spring,
                "frequency_hz": m.frequency_hz,
                "damped_frequency_hz": m.damped_frequency_hz,
                "damping_ratio": m.damping_ratio,
                "stable": m.stable,
                "band_hz": list(m.band_hz),
                "frozen_mean_hz": m.frozen_mean_hz,
                "averaged_frequency_hz": m.averaged_frequency_hz,
                "averaged_damped_frequency_hz": m.averaged_damped_frequency_hz,
                "averaged_damping_ratio": m.averaged_damping_ratio,
                "averaged_stable": m.averaged_stable,
                "floquet_multiplier_abs": abs(m.multiplier),
                "floquet_multiplier_phase_rad": cmath.phase(m.multiplier),
                "shape": m.shape,
                "deflection_shape": m.deflection_shape,
            }
            for m in analysis.modes
        ],
        "excitation_orders": list(analysis.excitation_orders),
        "excitation_harmonics": {str(k): v for k, v in analysis.harmonics.items()},
        "campbell": {
            "speeds_rad_s": diagram.speeds.tolist(),
            "frequencies_hz": diagram.frequencies_hz.tolist(),
            "springs": list(diagram.springs),
            "orders": list(diagram.orders),
        },
        "critical_speeds": [
            {
                "campbell_curve": c.mode,  # column of campbell.frequencies_hz, not modes.csv's number
                "spring": c.spring,
                "order": c.order,
                "speed_rad_s": c.speed,
                "speed_rpm": c.rpm,
                "frequency_hz": c.frequency_hz,
            }
            for c in diagram.critical
        ],
    }
