"""`tampddl bench generate DOMAIN -o DIR`: a grid of instances in one folder, with the shared
domain file, each map once, and `index.tsv` (one line per instance: name, problem, parameters)
that the campaign scripts read. Nothing already in DIR is replaced without --force."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from tampddl.bench import draw
from tampddl.bench.instance import Instance, write_instance

EXIT_CLEAN, EXIT_INPUT_ERROR = 0, 2


def generators() -> dict[str, Callable[[str, int], list[tuple[Instance, np.ndarray]]]]:
    from tampddl.bench import delivery, doors, maze, rovers

    return {"doors": doors.generate, "maze": maze.generate, "rovers": rovers.generate,
            "delivery": delivery.generate}


def planned_files(instances: list[tuple[Instance, np.ndarray]]) -> list[str]:
    names = {"domain.pddl", "index.tsv"}
    for inst, _ in instances:
        names |= {f"{inst.name}.pddl", f"{inst.name}.yaml", f"{inst.map_stem}.png",
                  f"{inst.map_stem}.map.yaml"}
    return sorted(names)


def write_grid(folder: Path, instances: list[tuple[Instance, np.ndarray]]) -> Path:
    """Every instance, each map once, and the index; the index's path."""
    folder.mkdir(parents=True, exist_ok=True)
    maps: set[str] = set()
    lines = []
    for inst, grid in instances:
        if inst.map_stem not in maps:
            draw.write_map(grid, folder, inst.map_stem)
            maps.add(inst.map_stem)
        write_instance(folder, inst)
        params = " ".join(f"{k}={str(v).replace(' ', ',') or '-'}" for k, v in inst.params.items())
        lines.append(f"{inst.name}\t{inst.name}.pddl\t{params}")
    index = folder / "index.tsv"
    index.write_text("name\tproblem\tparameters\n" + "\n".join(lines) + "\n")
    return index


def run_generate(args: argparse.Namespace) -> int:
    if args.dim == "3d":
        print("tampddl: bench generate --dim 3d is not implemented yet (2D only)",
              file=sys.stderr)
        return EXIT_INPUT_ERROR
    if args.output.exists() and not args.output.is_dir():
        print(f"tampddl: {args.output} exists and is not a folder", file=sys.stderr)
        return EXIT_INPUT_ERROR
    instances = generators()[args.domain](args.grid, args.seed)
    existing = [n for n in planned_files(instances) if (args.output / n).exists()]
    if existing and not args.force:
        print(f"tampddl: {args.output / existing[0]} exists ({len(existing)} file(s) would be "
              "replaced); pass --force to replace them", file=sys.stderr)
        return EXIT_INPUT_ERROR
    try:
        write_grid(args.output, instances)
    except OSError as error:
        print(f"tampddl: cannot write {args.output}: {error.strerror or error}",
              file=sys.stderr)
        return EXIT_INPUT_ERROR
    print(f"wrote {len(instances)} {args.domain} instance(s) ({args.grid} grid, seed "
          f"{args.seed}) to {args.output}")
    return EXIT_CLEAN


def add_parser(commands) -> None:
    """`tampddl bench generate` on the command line's subparsers."""
    bench = commands.add_parser("bench", help="benchmark instances: the paper's four domains")
    actions = bench.add_subparsers(dest="bench_command", required=True, metavar="ACTION")
    gen = actions.add_parser("generate", help="write a grid of instances to a folder")
    gen.add_argument("domain", choices=["doors", "maze", "delivery", "rovers"])
    gen.add_argument("--dim", choices=["2d", "3d"], default="2d")
    gen.add_argument("--grid", choices=["paper", "small"], default="paper",
                     help="paper: the paper's instance grid; small: a few quick instances")
    gen.add_argument("--seed", type=int, default=0,
                     help="seeds the random choices (extra poses, closed doors, targets)")
    gen.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    gen.add_argument("--force", action="store_true", help="replace files that exist")
    gen.set_defaults(run=run_generate)
