"""The computations behind the numbers the README and docs/*.md quote.

A quoted number is tied to one of these functions by a tag in the text, an HTML comment
(invisible on the rendered page) after the paragraph or code block that quotes it::

    ... 110.4 rad/s after 1 s, 242.6 rad/s after 5 s. <!-- check: shop_air_run: 6.43e-09; 242.5; 110.4; 242.6 -->

The tag names a function of :data:`CHECKS` and lists the numbers exactly as the text
prints them, in the order the function returns them (``*`` for one the text does not
quote there); ``tests/meta/test_readme_numbers.py`` finds every tag in README.md and
docs/**/*.md, checks that each listed number is printed in the tag's section (from its
heading to the tag), runs the function and compares each result with the printed number
to its last printed digit. A function returns floats (compared by rounding) or strings
(compared exactly). Moving a paragraph with its tag to another page keeps it checked; a
computation may be quoted by several tags.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

import rotcyl

ROOT = Path(__file__).resolve().parents[1]
TAG = re.compile(r"<!--\s*check:\s*([\w]+)\s*:\s*(.*?)\s*-->", re.S)
HEADING = re.compile(r"^#{1,6} ", re.M)

#: name -> (computation, its group: "fast" or "air", for the test files that run them).
CHECKS: dict[str, tuple[Callable[[], list[float | str]], str]] = {}


def check(
    group: str = "fast",
) -> Callable[[Callable[[], list[float | str]]], Callable[[], list[float | str]]]:
    def register(fn: Callable[[], list[float | str]]) -> Callable[[], list[float | str]]:
        CHECKS[fn.__name__] = (functools.cache(fn), group)
        return fn

    return register


# ------------------------------------------------------------------ the compressed-air run


@functools.cache
def _shop_air() -> rotcyl.Run:
    return rotcyl.simulate(rotcyl.preset("shop-air"))


@check("air")
def shop_air_run() -> list[float | str]:
    """``rotcyl simulate shop-air``: residual, last revolution, speeds after 1 s and 5 s."""
    run = _shop_air()
    cycle = run.summary["cycle"]
    t, w = run.t, run["omega_block"]
    return [
        run.energy_balance_residual(),
        cycle["omega_mean"],
        cycle["shaft_power"],
        cycle["free_air_consumption"],
        cycle["mechanical_energy_change"],
        cycle["indicated_work"],
        float(np.interp(1.0, t, w)),
        float(w[-1]),
    ]


@check("air")
def shop_air_steady() -> list[float | str]:
    """The exergy efficiency of the last revolution of a 20 s run, steady by then."""
    run = rotcyl.simulate(rotcyl.preset("shop-air", ["simulation.t_end=20"]))
    return [run.summary["cycle"]["exergy_efficiency"]]


@check("air")
def shop_air_running_speed() -> list[float | str]:
    """The running speed under the 2 N m load (what ``rotcyl flywheel`` finds)."""
    from rotcyl.studies.map.operating import running_speed

    return [running_speed(rotcyl.preset("shop-air")).speed]


@check("air")
def starting_torque_shop_air() -> list[float | str]:
    """``rotcyl starting-torque shop-air``: peak, its angle, the start fraction and bands."""
    doc = rotcyl.starting_torque(rotcyl.preset("shop-air")).summary
    bands = [f"{lo:.1f}-{hi:.1f}" for lo, hi in doc["no_start_bands_deg"]]
    return [doc["max_torque"], doc["max_torque_angle_deg"], 100 * doc["start_fraction"], *bands]


@check("air")
def slider_crank_shop_air() -> list[float | str]:
    """The ``rotcyl slider-crank shop-air --speed 30`` example with its friction settings."""
    cfg = rotcyl.preset(
        "shop-air",
        [
            "friction.guide=0.1",
            "geometry.guide_length=0.03",
            "friction.block_bearing=0.0015",
            "friction.block_bearing_radius=0.01",
            "friction.crank_bearing=0.0015",
            "friction.crank_bearing_radius=0.01",
            "friction.pin=0.1",
            "friction.pin_radius=0.004",
        ],
    )
    s = rotcyl.slider_crank(cfg, speed=30.0).results
    sc, tu = s["slider_crank"], s["tusi"]
    return [
        sc["side_force_peak"],
        sc["side_force_gas_peak"],
        tu["piston_lateral_peak"],
        tu["guide_piston_normal_peak"],
        tu["guide_stone_normal_peak"],
        sc["power_loss_total"],
        tu["power_loss_total"],
        sc["shaking_orders"][1],
        sc["shaking_orders"][2],
        tu["shaking_orders"][2],
        sc["torque"]["fluctuation"],
        tu["torque"]["fluctuation"],
    ]


@check("air")
def optimize_cutoff_quick() -> list[float | str]:
    """The quick ``rotcyl optimize shop-air --study steady-cycle`` example."""
    opt = rotcyl.optimize(
        rotcyl.preset("shop-air"),
        {"pneumatics.admission_end": (1.0, 2.8)},
        "max:cycle.exergy_efficiency",
        constraints=["cycle.shaft_power>=500"],
        popsize=3,
        maxiter=1,
        study="steady-cycle",
        speed=150.0,
    )
    assert opt.best is not None
    return [
        opt.best_metrics["cycle.exergy_efficiency"],
        opt.best["pneumatics.admission_end"],
        opt.best_metrics["cycle.shaft_power"],
    ]


@check("air")
def exhaust_line_temperature() -> list[float | str]:
    """The adiabatic exhaust line's mean air temperature, steady cycles of the losses example."""
    from rotcyl.coupled.cycle import steady_cycle

    cfg = rotcyl.load_config(ROOT / "docs" / "examples" / "shop-air-losses.toml")
    return [float(np.mean(steady_cycle(cfg, w).result["T_exhaust_line"])) for w in (100.0, 250.0)]


# ------------------------------------------------------------------ the mechanism


@check()
def paper_case() -> list[float | str]:
    """The paper case: J, the swing's energy, imbalance and torque ripple, the offset's
    largest swing, the imbalance re-run's mean speed, the efficiencies [%]."""
    case = rotcyl.paper(with_multibody=False)
    swing = case.summary["speed_swing"]
    sources = {s["name"]: s for s in swing["sources"]}
    mean_row = swing["oscillating_comparison"][0]
    assert mean_row["column"] == "omega_block" and mean_row["sense"] == "mean value"
    efficiency = {e["name"]: e["efficiency"] for e in case.summary["efficiency"]}
    prototype = next(v for k, v in efficiency.items() if k.startswith("prototype"))
    return [
        case.summary["reduced_inertia"]["mean"],
        swing["energy_swing_J"],
        sources["piston/stone mass imbalance under gravity"]["value"],
        swing["torque_ripple_amplitude_Nm"]["order_2"],
        sources["piston centre-of-mass offset"]["largest_swing"],
        mean_row["rotcyl_Lagrange"],
        100 * efficiency["steel"],
        100 * prototype,
    ]


@check()
def steel_modes() -> list[float | str]:
    """The steel preset's modes at 20 rad/s, and its critical speeds [rpm]: order 2, order 1."""
    doc = rotcyl.modes(rotcyl.preset("steel")).summary
    frequencies = sorted(m["frequency_hz"] for m in doc["modes"])
    rpm = {
        k: sorted(c["speed_rpm"] for c in doc["critical_speeds"] if c["order"] == k) for k in (1, 2)
    }
    return [*frequencies, *rpm[2], *rpm[1]]


@check()
def losses_presets() -> list[float | str]:
    """``rotcyl losses`` on the three presets with published coefficients: the friction per
    revolution [J], the largest couple's share, the efficiency and the paper formula [%]."""
    out: list[float | str] = []
    for name in ("tribo-steel", "tribo-prototype", "tribo-bronze"):
        doc = rotcyl.losses(rotcyl.preset(name)).summary
        out += [
            doc["friction_work_j"],
            100 * max(doc["shares"].values()),
            100 * doc["mechanical_efficiency"],
            100 * doc["paper_efficiency"],
        ]
    return out


@check()
def balance_example() -> list[float | str]:
    """The ``rotcyl balance paper`` example: the counterweights, the peaks before and after."""
    cfg = rotcyl.preset(
        "paper",
        ["simulation.t_end=0.4", "mass.aux_stone_mass=0.4", "geometry.piston_com_offset=0.01"],
    )
    doc = rotcyl.balance(cfg).summary
    return [
        doc["counterweights"]["crank_unbalance"],
        doc["counterweights"]["block_unbalance"],
        doc["before"]["peak_force"],
        doc["after"]["peak_force"],
    ]


@check()
def mbs_compliant_example() -> list[float | str]:
    """The ``mbs-compliant`` run of 0.3 s with a 2 kg piston unit."""
    cfg = rotcyl.preset(
        "paper",
        ['simulation.model="mbs-compliant"', "simulation.t_end=0.3", "mass.piston_mass=2"],
    )
    return [rotcyl.simulate(cfg).energy_balance_residual()]


@check()
def gap_law() -> list[float | str]:
    """The gap law against the independent series solution, and the old blend, over the
    gaps and pressure differences of tests/air/test_gap_series.py."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent / "air"))
    import test_gap_series as series

    gaps = series.GapSet(
        *(np.array(v) for v in zip(*series.GAPS, strict=True)), series.CD, series.B
    )
    worst_law = worst_blend = 0.0
    for dp in series.DIFFERENCES:
        got, lam, ent = series.flows(gaps, series.P_AMBIENT + dp, series.P_AMBIENT)
        blend = gaps.blend(lam, ent)
        for g in range(len(series.GAPS)):
            want, _ = series.series_oracle(gaps, g, series.P_AMBIENT + dp, series.P_AMBIENT)
            worst_law = max(worst_law, abs(got[g] / want - 1.0))
            worst_blend = max(worst_blend, abs(blend[g] / want - 1.0))
    return [worst_law, 100 * worst_blend]


# ------------------------------------------------------------------ the tags


def documents() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def tags() -> list[tuple[str, str, list[str], str]]:
    """(document, check name, printed numbers, the text the tag closes) of every tag."""
    found = []
    for path in documents():
        text = path.read_text(encoding="utf-8")
        for match in TAG.finditer(text):
            # the section the tag is in, from its heading to the tag, the tags left out
            headings = list(HEADING.finditer(text, 0, match.start()))
            window = TAG.sub("", text[headings[-1].start() if headings else 0 : match.start()])
            values = [v.strip() for v in match.group(2).split(";") if v.strip()]
            found.append((path.relative_to(ROOT).as_posix(), match.group(1), values, window))
    return found


def printed_equal(printed: str, value: float | str) -> bool:
    """Whether ``value`` printed to the digits of ``printed`` gives ``printed`` (``*``: a
    value the text does not quote here)."""
    if printed == "*":
        return True
    if isinstance(value, str):
        return value == printed
    text = printed.replace("−", "-").replace("·10", "e").replace(",", "")
    mantissa, _, exponent = text.lower().partition("e")
    scale = 10.0 ** int(exponent) if exponent else 1.0
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    unit = 10.0**-decimals * scale
    return abs(value - float(mantissa) * scale) <= 0.5 * unit * (1.0 + 1e-9)


def run_checks(group: str) -> None:
    wrong = []
    for doc, name, values, _ in tags():
        compute, its_group = CHECKS[name]
        if its_group != group:
            continue
        got = compute()
        assert len(got) == len(values), f"{doc}: {name}: {len(values)} printed, {len(got)} computed"
        wrong += [
            f"{doc}: {name}[{i}]: printed {printed}, computed {value!r}"
            for i, (printed, value) in enumerate(zip(values, got, strict=True))
            if not printed_equal(printed, value)
        ]
    assert wrong == []
