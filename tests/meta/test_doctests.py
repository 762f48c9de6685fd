"""The docstring examples of the front door run, and every public function has one.

Each docstring with examples in :mod:`rotcyl.api` (its modules), :mod:`rotcyl.app.page` (``app_page``),
:mod:`rotcyl.config.parameters`, the
module that defines :class:`rotcyl.EngineConfig` (``with_values``), the key and metric
registries, the extras and the figure options is one test, run by
:class:`doctest.DocTestRunner` with ``ELLIPSIS``. Examples too slow for a doctest (over
about 5 s) carry ``# doctest: +SKIP`` and say why in the docstring; they still count as
examples.
"""

from __future__ import annotations

import doctest
import inspect
import io
import sys
from types import ModuleType

import numpy as np
import pytest

import rotcyl
import rotcyl.api
import rotcyl.api.calibration
import rotcyl.api.design
import rotcyl.api.export
import rotcyl.api.parts
import rotcyl.api.pictures
import rotcyl.api.range
import rotcyl.api.runs
import rotcyl.api.studies
import rotcyl.app.page
import rotcyl.config.keys
import rotcyl.config.parameters
import rotcyl.extras
import rotcyl.metrics
import rotcyl.output.figure_options

#: The modules of the front door (``rotcyl.api`` re-exports their functions).
API_MODULES = (
    rotcyl.api.runs,
    rotcyl.api.studies,
    rotcyl.api.design,
    rotcyl.api.pictures,
    rotcyl.api.export,
    rotcyl.api.parts,
    rotcyl.api.calibration,
    rotcyl.api.range,
)
MODULES: tuple[ModuleType, ...] = tuple(
    dict.fromkeys(
        (
            *API_MODULES,
            rotcyl.app.page,
            rotcyl.config.parameters,
            sys.modules[rotcyl.EngineConfig.__module__],
            # the units and the options of the outputs (issue 23)
            rotcyl.config.keys,
            rotcyl.metrics,
            rotcyl.extras,
            rotcyl.output.figure_options,
        )
    )
)

#: The public functions of the front door (checked against its source below).
API_FUNCTIONS = (
    "preset",
    "load_config",
    "simulate",
    "simulate_many",
    "sweep",
    "sensitivity",
    "optimize",
    "compare",
    "modes",
    "operating_map",
    "flywheel",
    "tank_run",
    "starting_torque",
    "paper",
    "plot_mechanism",
    "animate",
    "slider_crank",
    "balance",
    "losses",
    "pv_compare",
    "simulate_steps",
    "export_fmu",
    "linearise",
    "strength",
    "strength_envelope",
    "trade",
    "materials",
    "identify",
    "range_study",
)


def _with_examples(module: ModuleType) -> list[doctest.DocTest]:
    return [t for t in doctest.DocTestFinder().find(module) if t.examples]


DOCTESTS = [t for m in MODULES for t in _with_examples(m)]


def test_the_public_api_is_the_listed_one() -> None:
    defined = {
        name
        for name, obj in vars(rotcyl.api).items()
        if inspect.isfunction(obj) and obj.__module__.startswith("rotcyl.api.")
        and not name.startswith("_")
    }
    assert defined == set(API_FUNCTIONS)


@pytest.mark.parametrize("name", API_FUNCTIONS)
def test_every_public_api_function_has_an_example(name: str) -> None:
    module = getattr(rotcyl.api, name).__module__
    names = {t.name for m in API_MODULES for t in _with_examples(m)}
    assert f"{module}.{name}" in names, f"rotcyl.api.{name} has no Examples section"


def test_app_page_has_an_example() -> None:
    """``rotcyl.app_page`` lives with the page it makes (:mod:`rotcyl.app.page`)."""
    assert rotcyl.app_page is rotcyl.app.page.app_page
    names = {t.name for t in _with_examples(rotcyl.app.page)}
    assert "rotcyl.app.page.app_page" in names


def test_with_values_has_an_example() -> None:
    module = sys.modules[rotcyl.EngineConfig.__module__]
    names = {t.name for t in _with_examples(module)}
    assert f"{module.__name__}.EngineConfig.with_values" in names


@pytest.mark.parametrize("test", DOCTESTS, ids=[t.name for t in DOCTESTS])
@pytest.mark.slow
@pytest.mark.skipif(int(np.__version__.split(".")[0]) < 2,
                    reason="the examples print numpy 2's reprs, e.g. np.float64(0.44)")
def test_example_passes(test: doctest.DocTest) -> None:
    out = io.StringIO()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    result = runner.run(test, out=out.write, clear_globs=True)
    assert result.failed == 0, out.getvalue()
