"""``rotcyl derive``: print the derived equations of the rigid, elastic or air-drive model."""

from __future__ import annotations

import argparse

from rotcyl.cli.arguments import arg
from rotcyl.cli.command import Command
from rotcyl.cli.library import (
    elastic_coordinates,
    elastic_numeric,
    parameters,
    pneumatic_derivation,
    rigid_numeric,
)


def derive(args: argparse.Namespace) -> int:
    if args.model == "elastic":
        return _derive_elastic(args)
    if args.model == "pneumatic":
        return _derive_pneumatic(args)
    data = rigid_numeric.load_derivation()
    shown = data["latex"] if args.latex else data["text"]
    sections = [
        ("Kinetic energy of each body [J]", [k for k in shown if k.startswith("T_")]),
        ("Energies and generalised force", ["T", "V", "D", "Q"]),
        ("Reduced 1-DOF model", ["J", "dJ/dphi", "dV/dphi", "c"]),
        (
            "Equation of motion (Lagrange, 2nd kind): J phi'' + 1/2 J' phi'^2 + V' + c phi' = Q",
            ["equation of motion"],
        ),
    ]
    print("Rigid model, generalised coordinate phi (block angle), omega = phi', alpha = phi''.")
    print("Symbols:")
    for name, section, key, unit, meaning in parameters.SYMBOL_TABLE:
        source = "geometry.stroke / 4" if key == "crank_radius" else f"{section}.{key}"
        print(f"  {name:5s} = {source:28s} [{unit}]  {meaning}")
    _print_sections(shown, sections)
    return 0


def _print_sections(shown: dict[str, str], sections: list[tuple[str, list[str]]]) -> None:
    """Print derived expressions under titled headings, one ``key = expression`` each."""
    for title, keys in sections:
        print(f"\n== {title}")
        for key in keys:
            body = shown[key]
            print(f"{key} =\n{body}" if "\n" in body else f"{key} = {body}")


def _derive_elastic(args: argparse.Namespace) -> int:
    data = elastic_numeric.load_derivation(parameters.SPRINGS)
    shown = data["latex"] if args.latex else data["text"]
    print(
        "Elastic model (the paper's full model, its Eqs. 9-11), every spring finite. "
        "A spring set to inf (rigid) removes its coordinate."
    )
    print("Generalised coordinates q (rates q', accelerations q''; plain symbols name_d, name_dd):")
    for name, column, unit, meaning, paper in elastic_coordinates.COORDINATES:
        print(f"  {name:7s} [{unit}]  column {column:11s} paper {paper:5s} {meaning}")
    print("Paper symbols:")
    for paper, ours in elastic_coordinates.PAPER_MAPPING:
        print(f"  {paper:7s} {ours}")
    print("Symbols:")
    for name, section, key, unit, meaning in (
        *parameters.SYMBOL_TABLE,
        *parameters.ELASTIC_SYMBOL_TABLE,
    ):
        source = "geometry.stroke / 4" if key == "crank_radius" else f"{section}.{key}"
        print(f"  {name:5s} = {source:28s} [{unit}]  {meaning}")
    sections = [
        ("Kinetic energy of each body [J]", [k for k in shown if k.startswith("T_")]),
        (
            "Energies: T, gravity, elastic, Rayleigh dissipation D",
            ["T", "V_gravity", "V_elastic", "D"],
        ),
        ("Coordinates", ["q"]),
        ("Mass matrix M = d2T/dq'dq'", ["M"]),
        ("Coriolis and centrifugal terms C(q, q')", ["C"]),
        ("Damping matrix B = d2D/dq'dq'", ["B"]),
        ("Stiffness matrix K = J_d^T diag(k) J_d (K dq = dV_elastic/dq)", ["K"]),
        ("Deflection from the rigid configuration dq = q - q_rigid(phi)", ["dq"]),
        ("Gravity G = dV_gravity/dq", ["G"]),
        ("Generalised loads F", ["F"]),
        ("Equations of motion (Lagrange, 2nd kind)", ["equation of motion"]),
    ]
    _print_sections(shown, sections)
    return 0


def _derive_pneumatic(args: argparse.Namespace) -> int:
    air = pneumatic_derivation
    shown = air.pneumatic_text(air.derive_pneumatic(), latex=args.latex)
    print(
        "Compressed-air drive: two chambers on the rigid model; states phi, omega and per "
        "chamber the air mass m and temperature T."
    )
    print("Symbols:")
    for name, key, unit, meaning in air.PNEUMATIC_SYMBOLS:
        print(f"  {name:9s} = {key:40s} [{unit}]  {meaning}")
    sections = [
        (
            "Chamber volumes from the rod pin's stroke coordinate",
            ["s (rod pin along u)", "V1", "V2"],
        ),
        ("Their derivatives", ["dV1/dphi", "dV2/dphi"]),
        ("Generalised force by virtual work (= sum (p_i - p_a) dV_i/dphi)", ["Q_pneu"]),
        ("Mass balance of a chamber", ["dm/dt"]),
        ("Energy balance of a chamber, ideal gas (U = m c_v T)", ["dT/dt", "Vdot", "p"]),
    ]
    _print_sections(shown, sections)
    print(
        "\n== Coupled equation of motion\n"
        "J phi'' + 1/2 J' phi'^2 + V' + c phi' = Q + Q_pneu   (J, V, c, Q: 'rotcyl derive')"
    )
    print("\n== Constitutive laws")
    for title, text in air.CONSTITUTIVE:
        print(f"{title}: {text}")
    return 0


COMMANDS = (
    Command(
        "derive",
        help="print the derived energies and equation of motion",
        arguments=(
            arg("--latex", action="store_true", help="print LaTeX instead of text"),
            arg(
                "--model",
                choices=("rigid", "elastic", "pneumatic"),
                default="rigid",
                help="rigid 1-DOF model (default), the elastic model (M, C, B, K, G, F) or the "
                "compressed-air drive (volumes, torque, chamber balances)",
            ),
        ),
        action=derive,
    ),
)
