"""What every generator writes: a domain, a problem, its manifest and a map, and a line in
the grid's index. Shared so that each domain's module only says what differs."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

Pose = tuple[float, float, float]


@dataclass
class Instance:
    """One generated problem, before it is written."""

    name: str                      # file stem of the problem and its manifest
    domain: str                    # which file of tampddl/bench/domains
    map_stem: str                  # STEM.png and STEM.map.yaml, shared by a grid's instances
    problem: str                   # PDDL text
    manifest: str                  # YAML text
    params: dict[str, object] = field(default_factory=dict)


def domain_text(name: str) -> str:
    return resources.files("tampddl.bench").joinpath(f"domains/{name}.pddl").read_text()


def pose_lines(poses: dict[str, Pose]) -> list[str]:
    """Manifest lines `  name: [x, y, yaw]`, numbers as short as they are exact."""
    return [f"  {name}: [{_num(x)}, {_num(y)}, {_num(yaw)}]" for name, (x, y, yaw) in
            poses.items()]


def _num(value: float) -> str:
    return f"{round(value, 4):g}"


def write_instance(folder: Path, instance: Instance) -> tuple[Path, Path]:
    """domain.pddl, NAME.pddl and NAME.yaml in `folder` (the map is written by the caller)."""
    domain = folder / "domain.pddl"
    domain.write_text(domain_text(instance.domain))
    problem = folder / f"{instance.name}.pddl"
    problem.write_text(instance.problem)
    (folder / f"{instance.name}.yaml").write_text(instance.manifest)
    return domain, problem
