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
from tampddl.bench.world3d import World3D

EXIT_CLEAN, EXIT_INPUT_ERROR = 0, 2
World = np.ndarray | World3D      # a 2D occupancy grid or a 3D world's meshes
DIMENSIONS = {"doors": ("2d",), "maze": ("2d", "3d"), "delivery": ("2d", "3d"),
              "rovers": ("2d", "3d")}


def generators() -> dict[str, Callable[..., list[tuple[Instance, World]]]]:
    from tampddl.bench import delivery, doors, maze, rovers

    return {"doors": doors.generate, "maze": maze.generate, "rovers": rovers.generate,
            "delivery": delivery.generate}


def generate_grid(domain: str, grid: str, seed: int, dim: str = "2d") -> list[
        tuple[Instance, World]]:
    """The instances of one domain's grid, in 2D or 3D (Doors is 2D only)."""
    if dim == "2d":
        return generators()[domain](grid, seed)
    return generators()[domain](grid, seed, dim)


def map_files(world: World, stem: str) -> list[str]:
    if isinstance(world, World3D):
        return world.files(stem)
    return [f"{stem}.png", f"{stem}.map.yaml"]


def planned_files(instances: list[tuple[Instance, World]]) -> list[str]:
    names = {"domain.pddl", "index.tsv"}
    for inst, world in instances:
        names |= {f"{inst.name}.pddl", f"{inst.name}.yaml", *map_files(world, inst.map_stem)}
    return sorted(names)


def write_grid(folder: Path, instances: list[tuple[Instance, World]]) -> Path:
    """Every instance, each map once, and the index; the index's path."""
    folder.mkdir(parents=True, exist_ok=True)
    maps: set[str] = set()
    lines = []
    for inst, world in instances:
        if inst.map_stem not in maps:
            if isinstance(world, World3D):
                world.write(folder, inst.map_stem)
            else:
                draw.write_map(world, folder, inst.map_stem)
            maps.add(inst.map_stem)
        write_instance(folder, inst)
        params = " ".join(f"{k}={str(v).replace(' ', ',') or '-'}" for k, v in inst.params.items())
        lines.append(f"{inst.name}\t{inst.name}.pddl\t{params}")
    index = folder / "index.tsv"
    index.write_text("name\tproblem\tparameters\n" + "\n".join(lines) + "\n")
    return index


def run_generate(args: argparse.Namespace) -> int:
    if args.dim not in DIMENSIONS[args.domain]:
        print(f"tampddl: {args.domain} is 2D only (as in the paper); --dim 3d is for maze, "
              "delivery and rovers", file=sys.stderr)
        return EXIT_INPUT_ERROR
    if args.output.exists() and not args.output.is_dir():
        print(f"tampddl: {args.output} exists and is not a folder", file=sys.stderr)
        return EXIT_INPUT_ERROR
    instances = generate_grid(args.domain, args.grid, args.seed, args.dim)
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
    print(f"wrote {len(instances)} {args.domain} {args.dim.upper()} instance(s) ({args.grid} "
          f"grid, seed {args.seed}) to {args.output}")
    return EXIT_CLEAN


def add_parser(commands) -> None:
    """`tampddl bench generate` on the command line's subparsers."""
    bench = commands.add_parser("bench", help="benchmark instances: the paper's four domains")
    actions = bench.add_subparsers(dest="bench_command", required=True, metavar="ACTION")
    gen = actions.add_parser("generate", help="write a grid of instances to a folder")
    gen.add_argument("domain", choices=["doors", "maze", "delivery", "rovers"])
    gen.add_argument("--dim", choices=["2d", "3d"], default="2d",
                     help="2d: PNG maps; 3d: STL meshes and SE(3) poses (not for doors)")
    gen.add_argument("--grid", choices=["paper", "small"], default="paper",
                     help="paper: the paper's instance grid; small: a few quick instances")
    gen.add_argument("--seed", type=int, default=0,
                     help="seeds the random choices (extra poses, closed doors, targets)")
    gen.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    gen.add_argument("--force", action="store_true", help="replace files that exist")
    gen.set_defaults(run=run_generate)
