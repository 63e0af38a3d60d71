"""A grid of instances in one folder, with the shared domain file, each map once, and
`index.tsv` (one line per instance: name, problem, parameters) that the campaign scripts
read; the command is `tampddl bench generate` (tampddl/commands/bench.py)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from tampddl.bench import draw
from tampddl.bench.instance import Instance, write_instance
from tampddl.bench.world3d import World3D

World = np.ndarray | World3D      # a 2D occupancy grid or a 3D world's meshes
DIMENSIONS = {"doors": ("2d",), "maze": ("2d", "3d"), "delivery": ("2d", "3d"),
              "rovers": ("2d", "3d"), "rovers-simple": ("2d", "3d"), "fetch": ("2d",),
              "timed-doors": ("2d",), "timed-delivery": ("2d",)}


def generators() -> dict[str, Callable[..., list[tuple[Instance, World]]]]:
    from tampddl.bench import delivery, doors, fetch, maze, rovers, timed

    return {"doors": doors.generate, "maze": maze.generate, "rovers": rovers.generate,
            "rovers-simple": rovers.generate_simple,
            "delivery": delivery.generate, "fetch": fetch.generate,
            "timed-doors": timed.generate, "timed-delivery": timed.generate_delivery}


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
