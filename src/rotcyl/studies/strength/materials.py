"""``rotcyl materials``: the materials table as a result (shipped values and user ones).

The table itself (values, sources, friction pairs, the paper's sets) is read by
:mod:`rotcyl.config_materials`; :func:`materials` returns it as a :class:`MaterialList`
with the usual views: a DataFrame, a text table for the terminal, ``summary.json`` with
every value's source, and ``save(folder)``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.config.materials import Material, MaterialTable, material_table
from rotcyl.config.sections import EngineConfig
from rotcyl.results import Saveable

if TYPE_CHECKING:  # pragma: no cover
    import pandas

#: Columns of ``materials.csv``.
CSV_COLUMNS: tuple[str, ...] = (
    "name",
    "origin",
    "friction_class",
    "density_kg_m3",
    "youngs_modulus_pa",
    "poisson_ratio",
    "yield_strength_pa",
    "ultimate_strength_pa",
    "fatigue_strength_pa",
    "fatigue_cycles",
    "description",
)


def _row(name: str, m: Material, origin: str) -> list[Any]:
    se = m.fatigue_strength()
    return [
        name, origin, m.friction_class or "", m.density, m.youngs_modulus, m.poisson_ratio,
        m.yield_strength, m.ultimate_strength, math.nan if se is None else se,
        math.nan if m.endurance_cycles is None else m.endurance_cycles, m.description,
    ]


@dataclass(frozen=True)
class MaterialList(Saveable):
    """The materials a config can name: the result of :func:`materials`.

    Attributes
    ----------
    table : MaterialTable
        Materials, friction pairs and sets.
    config : EngineConfig or None
        The config whose user materials are included (None: the shipped table alone).
    """

    table: MaterialTable = field(repr=False)
    config: EngineConfig | None = field(default=None, repr=False)  # type: ignore[assignment]

    def rows(self) -> list[list[Any]]:
        """The rows of ``materials.csv``."""
        user = set(self.table.user)
        return [
            _row(n, m, "config" if n in user else "shipped") for n, m in self.table.materials.items()
        ]

    @property
    def message(self) -> str:
        """One line: how many materials, pairs and sets."""
        return (
            f"{len(self.table.materials)} materials ({len(self.table.user)} from the config), "
            f"{len(self.table.pairs)} friction pairs, material sets {', '.join(self.table.sets)}"
        )

    def text(self) -> str:
        """The table for a terminal: name, class, rho, E, nu, Sy, Sut, Se' (MPa, GPa)."""
        head = f"{'name':32} {'class':19} {'rho':>6} {'E':>6} {'nu':>5} {'Sy':>6} {'Sut':>6} {'Se':>6}"
        units = f"{'':32} {'':19} {'kg/m3':>6} {'GPa':>6} {'-':>5} {'MPa':>6} {'MPa':>6} {'MPa':>6}"
        lines = [head, units]
        for r in self.rows():
            se = "-" if math.isnan(r[8]) else f"{r[8] / 1e6:.0f}"
            lines.append(
                f"{r[0]:32} {r[2]:19} {r[3]:6.0f} {r[4] / 1e9:6.1f} {r[5]:5.3f} "
                f"{r[6] / 1e6:6.0f} {r[7] / 1e6:6.0f} {se:>6}"
            )
        return "\n".join(lines)

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document: every value with its source, the pairs and sets."""
        from rotcyl.studies.strength.files import json_number

        return json_number(
            {
                "materials": {
                    n: {**m.model_dump(), "fatigue_strength_pa": m.fatigue_strength()}
                    for n, m in self.table.materials.items()
                },
                "user_materials": list(self.table.user),
                "friction_pairs": [p.model_dump() for p in self.table.pairs],
                "sets": self.table.sets,
                "message": self.message,
            }
        )

    def to_pandas(self) -> pandas.DataFrame:
        """``materials.csv`` as a DataFrame indexed by ``name``; units in ``attrs["units"]``."""
        import pandas as pd

        from rotcyl.studies.strength.files import units_of

        frame = pd.DataFrame(self.rows(), columns=list(CSV_COLUMNS)).set_index("name")
        frame.attrs["units"] = units_of("materials.csv", CSV_COLUMNS)
        return frame

    def plot(self) -> None:
        """The table has no figure (``rotcyl materials`` writes none)."""
        return None

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``materials.csv`` and ``summary.json``."""
        from rotcyl.output.writers import write_json, write_text_atomic
        from rotcyl.studies.strength.files import csv_text

        write_text_atomic(Path(folder) / "materials.csv", csv_text(CSV_COLUMNS, self.rows()))
        write_json(Path(folder) / "summary.json", self.summary)

    def save(
        self, folder: str | os.PathLike[str], overwrite: bool = False, figures: bool = True
    ) -> Path:
        """Write ``materials.csv`` and ``summary.json`` into ``folder`` under the output
        rules (``config.toml`` only when a config was given)."""
        from rotcyl.output.folder import output_folder, plan_output, write_config_toml

        plan = plan_output(
            folder, overwrite=overwrite, option="folder", argv=("rotcyl.api", "MaterialList"),
            figures=figures,
        )
        with output_folder(plan) as tmp:
            self.write_into(tmp, figures=figures)
            if self.config is not None:
                write_config_toml(tmp, self.config)
        return plan.target


def materials(config: EngineConfig | None = None) -> MaterialList:
    """The shipped materials table, with the user materials of ``config``'s ``[parts]``."""
    user = None if config is None or config.parts is None else config.parts.materials
    return MaterialList(material_table(user), config)
