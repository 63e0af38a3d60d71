"""`tampddl bench generate DOMAIN [--dim 2d|3d] [--grid paper|small] -o DIR`: the paper's
benchmark instances, drawn on disk. Nothing already in DIR is replaced without --force."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampddl.bench.generate import DIMENSIONS, generate_grid, planned_files, write_grid
from tampddl.commands.common import folder_problem
from tampddl.exit_codes import EXIT_INPUT_ERROR, EXIT_SUCCESS


def run(args: argparse.Namespace) -> int:
    if args.dim not in DIMENSIONS[args.domain]:
        print(f"tampddl: {args.domain} is 2D only; --dim 3d is for maze, delivery and rovers",
              file=sys.stderr)
        return EXIT_INPUT_ERROR
    problem = folder_problem(args.output)
    if problem:
        print(f"tampddl: {problem}", file=sys.stderr)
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
    return EXIT_SUCCESS


def add_parser(commands, help_line: str) -> None:
    """`tampddl bench generate` on the command line's subparsers."""
    bench = commands.add_parser("bench", help=help_line)
    actions = bench.add_subparsers(dest="bench_command", required=True, metavar="ACTION")
    gen = actions.add_parser("generate", help="write a grid of instances to a folder")
    gen.add_argument("domain", choices=list(DIMENSIONS),
                     help="the benchmark domain to generate (rovers: IPC's Rover with motion, "
                     "as in the paper; rovers-simple: a simplified Rovers example; fetch: "
                     "carrying; timed-doors, timed-delivery: durative moves of 1-3 robots; "
                     "rovers-simple and the last three not in the paper)")
    gen.add_argument("--dim", choices=["2d", "3d"], default="2d",
                     help="2d: PNG maps; 3d: STL meshes and SE(3) poses (not for doors)")
    gen.add_argument("--grid", choices=["paper", "small"], default="paper",
                     help="paper: the paper's instance grid (fetch's full grid); small: a few quick "
                     "instances")
    gen.add_argument("--seed", type=int, default=0,
                     help="seeds the random choices (extra poses, closed doors, targets)")
    gen.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    gen.add_argument("--force", action="store_true", help="replace files that exist")
    gen.set_defaults(run=run)
