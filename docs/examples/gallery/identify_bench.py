"""Fitting the model to a bench record.

The block damping fitted to a coast-down record of the built engine
(`docs/examples/identify/coastdown_free.csv`: the speed in rpm at 50 Hz, air off), with
its standard error and 95 % interval, and the record beside the fitted model. The whole
worked example, three records and three keys, is `docs/examples/identify_example.py`.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)
here = Path(__file__).resolve().parents[1]
config = rotcyl.load_config(here / "identify-bench.toml")
record = here / "identify" / "coastdown_free.csv"
fit = rotcyl.identify(config, [record], {"damping.block": None})
print(fit.message)
print(fit.to_pandas()[["unit", "initial", "estimate", "standard_error", "ci95_lower", "ci95_upper"]])
fit.plot("coastdown_free").savefig(OUT / "coastdown_fit.png", dpi=100)
