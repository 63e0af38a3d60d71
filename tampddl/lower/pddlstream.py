"""Lower a checked Task to a PDDLStream problem folder (caelan/pddlstream).

PDDLStream's parser (Fast Downward's fork) takes no `:types` and no object fluents, lower-cases
every name, wants every domain constant in the constant map, and needs stream-certified
predicates to be static. So: types become unary predicates, an object fluent `(f x) - t`
becomes a predicate `(f ?x ?v)`, objects are Python values (their names), and the motion
constraints become streams that call tampddl's own motion layer on the problem's map.

Encodings of `(path M Q0 Q1 ... :avoid OBSTACLES)` on an action (docs/pddlstream.md):

- `derived` (default): a motion stream `(M Q0 ... Qn) -> (?t)` plans on the fixed map alone
  (static, so it certifies a static fact), a test stream `(?t ?o ?p)` per obstacle entry
  certifies that path ?t is clear of movable ?o at configuration ?p, and a derived
  `(blocked-k ?t ...)` holds when an obstacle stands where the path is not clear of it; the
  action needs `(not (blocked-k ?t ...))`. A path certified for one placement of the
  obstacles is therefore never usable after they move into it. A conditional obstacle
  `(when C ...)` blocks only where C holds: C joins that obstacle's part of `blocked-k`.
- `fluent`: the motion stream reads the obstacles' pose predicates as fluents (PDDLStream's
  `:fluents`) and plans around them where they stand; only the `adaptive`, `focused` and
  `binding` algorithms take fluent streams. It reads no `when` condition (L002).

A path that carries other movables (`:carry (C1 ..)`) gives them to its motion stream as
inputs after the mover, `(M C1 .. Q0 ...) -> (?t)`: the stream plans for the union body (the
carried footprints at their grasps, `motion/bodies.py`), and a carried movable never blocks
the path that carries it. What PDDLStream cannot express is an L002 diagnostic at its source.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from tampddl.check import task as t
from tampddl.check.types import TypeHierarchy
from tampddl.diagnostics import DiagnosticSink, Span
from tampddl.lower.up import LoweringError

ENCODINGS = ("derived", "fluent")
TOTAL_COST = "total-cost"
Sexp = list  # ["and", ...], ["not", x], ["exists", ["?a"], body], [pred, term, ...]


class Value(str):
    """An object of the task: a constant in domain.pddl, a Python value in problem.py."""


@dataclass
class Motion:
    """One path constraint of one action, and the names generated for it."""

    action: str
    index: int  # position among the action's constraints
    movable_type: str
    conf_type: str
    waypoints: int
    stream: str  # motion stream, certifies (stream M Q0 .. Qn ?t) and (traj ?t)
    traj: str  # unary predicate of its paths
    blocked: str  # derived predicate (derived encoding)
    tests: list[tuple[str, str, str]] = field(default_factory=list)  # (test, movable, conf type)
    fluents: list[str] = field(default_factory=list)  # pose predicates (fluent encoding)
    domain: list[list] = field(default_factory=list)  # static atoms over the stream's inputs
    obstacles: list[dict] = field(default_factory=list)  # fluent encoding: how to read them
    carried_types: list[str] = field(default_factory=list)  # stream inputs after the mover

    @property
    def inputs(self) -> list[str]:
        """The motion stream's inputs: mover, carried movables, configurations."""
        return ["?m", *[f"?c{i}" for i in range(len(self.carried_types))],
                *[f"?q{i}" for i in range(self.waypoints + 1)]]


@dataclass
class PddlStreamProblem:
    """The folder's contents: PDDL texts and the data problem.py is written from."""

    name: str
    encoding: str
    domain: str
    stream: str
    data: dict
    map_files: dict[str, Path]  # name in the folder -> source file

    def write(self, folder: Path, force: bool = False) -> list[Path]:
        from tampddl.lower.pddlstream_script import problem_script

        texts = {"domain.pddl": self.domain, "stream.pddl": self.stream,
                 "problem.py": problem_script(self.name, self.data)}
        targets = [folder / n for n in [*texts, *self.map_files]]
        existing = [p for p in targets if p.exists()]
        if existing and not force:
            raise FileExistsError(existing[0])
        folder.mkdir(parents=True, exist_ok=True)
        for name, text in texts.items():
            (folder / name).write_text(text, encoding="utf-8")
        for name, source in self.map_files.items():
            copy_map_file(source, folder / name, self.data["workspace"])
        return targets


def copy_map_file(source: Path, target: Path, workspace: dict) -> None:
    """Copy a map file; the ROS YAML's image is renamed to the copied image's name."""
    if workspace.get("kind") == "map" and target.name == workspace["file"]:
        meta = workspace["metadata"]
        lines = [f"image: {meta['image']}", f"resolution: {meta['resolution']}",
                 f"origin: {json.dumps(meta['origin'])}", f"negate: {int(meta['negate'])}",
                 f"occupied_thresh: {meta['occupied_thresh']}",
                 f"free_thresh: {meta['free_thresh']}", f"mode: {meta['mode']}"]
        target.write_text("\n".join(lines) + "\n", encoding="utf-8")
    else:
        shutil.copyfile(source, target)


def lower_to_pddlstream(task: t.Task, encoding: str = "derived") -> PddlStreamProblem:
    """Raises LoweringError (L002 diagnostics) for what PDDLStream cannot express."""
    return PddlStreamLowerer(task, encoding).run()


class Names:
    """PDDL predicate names (one namespace for types, predicates, fluents, generated ones)."""

    def __init__(self) -> None:
        self.used: set[str] = set()

    def take(self, wanted: str) -> str:
        name, n = wanted, 1
        while name in self.used:
            n += 1
            name = f"{wanted}-{n}"
        self.used.add(name)
        return name


class Fresh:
    """Variables that no user variable is called."""

    def __init__(self, taken: set[str]) -> None:
        self.taken, self.count = taken, 0

    def __call__(self, stem: str = "v") -> str:
        while True:
            self.count += 1
            name = f"?{stem}{self.count}"
            if name not in self.taken:
                self.taken.add(name)
                return name


def variable_names(node) -> set[str]:
    """Every variable name in a Task node, however deep."""
    found: set[str] = set()
    stack = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, t.Var):
            found.add(item.name)
        elif isinstance(item, (list, tuple)):
            stack.extend(item)
        elif isinstance(item, dict):
            stack.extend(item.values())
        elif dataclasses.is_dataclass(item) and not isinstance(item, type):
            stack.extend(getattr(item, f.name) for f in dataclasses.fields(item)
                         if f.name not in ("span", "at"))
    return found


def quantified_names(node) -> set[str]:
    """The names of the variables that quantifiers inside a Task node bind."""
    found: set[str] = set()
    stack = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, t.QuantF):
            found |= {v.name for v in item.variables}
            stack.append(item.body)
        elif isinstance(item, (list, tuple)):
            stack.extend(item)
        elif isinstance(item, (t.AndF, t.OrF)):
            stack.extend(item.parts)
        elif isinstance(item, t.NotF):
            stack.append(item.part)
        elif isinstance(item, t.ImplyF):
            stack.extend((item.left, item.right))
    return found


class PddlStreamLowerer:
    def __init__(self, task: t.Task, encoding: str):
        if encoding not in ENCODINGS:
            raise ValueError(f"unknown encoding {encoding!r}; one of {', '.join(ENCODINGS)}")
        self.task, self.encoding = task, encoding
        self.hierarchy = TypeHierarchy(task.types)
        self.sink = DiagnosticSink()
        self.names = Names()
        self.fresh = Fresh(variable_names([task.actions, task.derived, task.goal]))
        self.type_preds: dict[str, str] = {}
        self.preds: dict[str, str] = {}
        self.motions: list[Motion] = []
        self.costs = False
        self.mesh_files: dict[str, Path] = {}  # movables' meshes, copied next to problem.py

    def refuse_time(self) -> None:
        """PDDLStream plans are sequences of instantaneous actions."""
        durative = [a for a in self.task.actions.values() if isinstance(a, t.DurativeAction)]
        if durative:
            self.unsupported(durative[0].name_span, "PDDLStream has no durative actions")
            raise LoweringError(self.sink)
        if self.task.timed_init:
            self.unsupported(self.task.timed_init[0].span, "PDDLStream has no timed initial "
                             "literals", in_problem=True)
            raise LoweringError(self.sink)

    def unsupported(self, span: Span | None, message: str, in_problem: bool = False) -> None:
        file = self.task.problem_file if in_problem and self.task.problem_file else \
            self.task.domain_file
        self.sink.add(file, span, "L002", message)

    def run(self) -> PddlStreamProblem:
        self.refuse_time()
        self.declare_names()
        self.check_numbers()
        actions = [self.action(a) for a in self.task.actions.values()]
        derived = [self.derived(d) for d in self.task.derived.values()]
        derived += [self.blocked(m, spec_parts) for m, spec_parts in self.blocked_parts]
        init = self.init()
        goal = self.formula(self.task.goal) if self.task.goal is not None else ["and"]
        workspace, files = self.workspace()
        geometry = self.geometry()
        files.update(self.mesh_files)
        if self.sink.items:
            raise LoweringError(self.sink)
        domain = self.domain_text(actions, derived)
        name = self.task.problem_name or self.task.domain_name
        data = {"problem": name, "encoding": self.encoding, "domain_file": self.task.domain_file,
                "problem_file": self.task.problem_file, "init": init, "goal": goal,
                "constants": sorted(self.task.constants), "actions": self.action_data,
                "motions": [dataclasses.asdict(m) for m in self.motions],
                "costs": self.costs, "workspace": workspace, **geometry}
        return PddlStreamProblem(name, self.encoding, domain, self.stream_text(), data, files)

    # ------------------------------------------------------------ names and numbers

    def declare_names(self) -> None:
        for name in self.task.predicates:
            self.preds[name] = self.names.take(name)
        for name, function in self.task.functions.items():
            if not function.is_numeric:
                self.preds[name] = self.names.take(name)
        for name in self.task.derived:
            self.preds.setdefault(name, self.names.take(name))
        for name in self.task.types:
            if name != t.OBJECT:
                self.type_preds[name] = self.names.take(name)
        self.action_data: dict[str, dict] = {}
        self.blocked_parts: list[tuple[Motion, list]] = []

    def check_numbers(self) -> None:
        """PDDLStream takes numbers only as action costs: `(increase (total-cost) N)`."""
        for name, function in self.task.functions.items():
            if function.is_numeric and name != TOTAL_COST:
                self.unsupported(function.span, f"numeric fluent `{name}`: PDDLStream takes "
                                 "numbers only as action costs, `(increase (total-cost) N)`")
        metric = self.task.metric
        if metric is not None and not (
                metric.direction == "minimize" and isinstance(metric.expression, t.FluentTerm)
                and metric.expression.function.name == TOTAL_COST):
            self.unsupported(metric.span, "PDDLStream minimizes only `(total-cost)`", True)

    # ------------------------------------------------------------ types

    def type_condition(self, variable: str, types: t.TypeExpr) -> Sexp | None:
        preds = [self.type_preds[ty] for ty in types if ty in self.type_preds]
        if len(preds) < len(types):  # `object` among them: no condition
            return None
        atoms = [[p, variable] for p in preds]
        return atoms[0] if len(atoms) == 1 else ["or", *atoms]

    def stream_type(self, types: t.TypeExpr, builtin: str) -> str:
        """One unary predicate for a stream's domain (which takes no `or`)."""
        if len(types) == 1 and types[0] in self.type_preds:
            return types[0]
        return builtin

    def term_type(self, term) -> t.TypeExpr:
        if isinstance(term, t.FluentTerm):
            return term.function.type
        return term.type

    # ------------------------------------------------------------ formulas

    def term(self, term, reads: list) -> str:
        """A term as a variable or constant; fluent terms add (var, atom) to `reads`."""
        if isinstance(term, t.Var):
            return term.name
        if isinstance(term, t.Obj):
            return Value(term.name)
        if isinstance(term, t.FluentTerm):
            head = [self.preds[term.function.name], *[self.term(a, reads) for a in term.args]]
            for known, atom in reads:
                if atom[:-1] == head:  # read once, however often it is used
                    return known
            variable = self.fresh()
            reads.append((variable, [*head, variable]))
            return variable
        self.unsupported(getattr(term, "span", None), "PDDLStream has no numeric expressions")
        return "?error"

    def with_reads(self, body: Sexp, reads: list) -> Sexp:
        if not reads:
            return body
        return ["exists", [v for v, _ in reads], ["and", *[a for _, a in reads], body]]

    def formula(self, node) -> Sexp:
        if isinstance(node, t.PredAtom):
            reads: list = []
            atom = [self.preds[node.predicate.name], *[self.term(a, reads) for a in node.args]]
            return self.with_reads(atom, reads)
        if isinstance(node, t.Equals):
            return self.equals(node)
        if isinstance(node, t.AndF):
            return ["and", *[self.formula(p) for p in node.parts]]
        if isinstance(node, t.OrF):
            return ["or", *[self.formula(p) for p in node.parts]]
        if isinstance(node, t.NotF):
            return ["not", self.formula(node.part)]
        if isinstance(node, t.ImplyF):
            return ["imply", self.formula(node.left), self.formula(node.right)]
        if isinstance(node, t.QuantF):
            return self.quantified(node)
        self.unsupported(getattr(node, "span", None),
                         "numeric comparison: PDDLStream has no numeric fluents")
        return ["and"]

    def equals(self, node: t.Equals) -> Sexp:
        reads: list = []
        left, right = node.left, node.right
        if isinstance(right, t.FluentTerm) and not isinstance(left, t.FluentTerm):
            left, right = right, left
        if isinstance(left, t.FluentTerm):
            value = self.term(right, reads)
            atom = [self.preds[left.function.name], *[self.term(a, reads) for a in left.args],
                    value]
            return self.with_reads(atom, reads)
        return ["=", self.term(left, reads), self.term(right, reads)]

    def quantified(self, node: t.QuantF) -> Sexp:
        names = [v.name for v in node.variables]
        types = [c for v in node.variables if (c := self.type_condition(v.name, v.type))]
        body = self.formula(node.body)
        if node.kind == "exists":
            return ["exists", names, ["and", *types, body]]
        guard = types[0] if len(types) == 1 else ["and", *types]
        return ["forall", names, ["imply", guard, body] if types else body]

    # ------------------------------------------------------------ actions

    def action(self, action: t.Action) -> Sexp:
        parameters = [p.name for p in action.parameters]
        pre: list = [c for p in action.parameters if (c := self.type_condition(p.name, p.type))]
        extra: list = []  # fluent terms read at the top level become parameters
        motion_paths: list[int] = []
        for index, constraint in enumerate(action.motion):
            pre.extend(self.motion(action, index, constraint, extra, motion_paths))
        if action.precondition is not None:
            pre.append(self.formula(action.precondition))
        effect = self.effects(action, extra)
        pre.extend(atom for _, atom in extra)
        extra_params = [v for v, _ in extra]
        name = action.name
        self.action_data[name] = {"name": action.name, "arity": len(parameters),
                                  "paths": [len(parameters) + len(extra_params) + i
                                            for i in range(len(motion_paths))]}
        return [name, parameters + extra_params + motion_paths, ["and", *pre], effect]

    def motion(self, action: t.Action, index: int, constraint: t.MotionConstraint,
               extra: list, motion_paths: list) -> list:
        """The preconditions of one path constraint; declares its streams."""
        terms = [self.term(x, extra) for x in (constraint.movable, *constraint.carried,
                                               constraint.start, *constraint.waypoints)]
        trajectory = self.fresh("t")
        motion_paths.append(trajectory)
        stem = f"{action.name}-{index + 1}"
        movable_type = self.stream_type(self.term_type(constraint.movable), t.MOVABLE)
        conf_type = self.stream_type(self.term_type(constraint.start), t.CONFIGURATION)
        carried_types = [self.stream_type(self.term_type(c), t.MOVABLE)
                         for c in constraint.carried]
        for builtin in (movable_type, conf_type, *carried_types):
            self.type_preds.setdefault(builtin, self.names.take(builtin))
        motion = Motion(action.name, index, movable_type, conf_type, len(constraint.waypoints),
                        self.names.take(f"motion-{stem}"), self.names.take(f"traj-{stem}"),
                        self.names.take(f"blocked-{stem}"), carried_types=carried_types)
        self.motions.append(motion)
        motion.domain = self.static_domain(action, constraint)
        pre: list = [[motion.stream, *terms, trajectory]]
        if self.encoding == "fluent":
            self.fluent_obstacles(motion, constraint)
            return pre
        free = sorted(variable_names(constraint.obstacles) - variable_names(
            [s.variables for s in constraint.obstacles])
            - quantified_names([s.condition for s in constraint.obstacles]))
        parts = [self.obstacle_part(motion, j, spec, trajectory)
                 for j, spec in enumerate(constraint.obstacles)]
        if parts:
            self.blocked_parts.append((motion, [trajectory, free, parts]))
            pre.append(["not", [motion.blocked, trajectory, *free]])
        return pre

    def static_domain(self, action: t.Action, constraint: t.MotionConstraint) -> list[list]:
        """Static atoms of the action's precondition over the path's own variables: the
        motion stream is needed only where they hold (the maze's `(= (open-pose ?d) ?to)`
        keeps a door's motions to its open pose), so they join the stream's domain."""
        inputs = {}
        terms = (constraint.movable, *constraint.carried, constraint.start,
                 *constraint.waypoints)
        stream_inputs = ["?m", *[f"?c{i}" for i in range(len(constraint.carried))],
                         *[f"?q{i}" for i in range(len(constraint.waypoints) + 1)]]
        for term, name in zip(terms, stream_inputs):
            if not isinstance(term, t.Var):
                return []
            inputs.setdefault(term.name, name)
        pre = action.precondition
        parts = pre.parts if isinstance(pre, t.AndF) else (pre,) if pre is not None else ()
        found = []
        for part in parts:
            atom = self.static_atom(part)
            if atom and all(a in inputs for a in atom[1:]):
                found.append([atom[0], *[inputs[a] for a in atom[1:]]])
        return found

    def static_atom(self, part) -> list | None:
        """`(p ?x ..)` or `(= (f ?x ..) ?y)` over variables, when p or f never changes."""
        if isinstance(part, t.PredAtom) and part.predicate.name not in self.changing:
            args = part.args
            head = self.preds[part.predicate.name]
        elif isinstance(part, t.Equals) and isinstance(part.left, t.FluentTerm) and \
                part.left.function.name not in self.changing:
            args = (*part.left.args, part.right)
            head = self.preds[part.left.function.name]
        else:
            return None
        if not all(isinstance(a, t.Var) for a in args):
            return None
        return [head, *[a.name for a in args]]

    @functools.cached_property
    def changing(self) -> set[str]:
        """Predicates and fluents some effect writes, and derived predicates."""
        names = set(self.task.derived)
        stack = [a.effect for a in self.task.actions.values()]
        while stack:
            effect = stack.pop()
            if isinstance(effect, (t.AddEff, t.DelEff)):
                names.add(effect.atom.predicate.name)
            elif isinstance(effect, t.AssignEff):
                names.add(effect.fluent.function.name)
            elif isinstance(effect, t.AndEff):
                stack.extend(effect.parts)
            elif isinstance(effect, (t.ForallEff, t.WhenEff)):
                stack.append(effect.body)
        return names

    def obstacle_part(self, motion: Motion, j: int, spec: t.ObstacleSpec, trajectory: str):
        """`(exists (vars ?p) (and types (pose ?o ?p) (not (cfree ?t ?o ?p))))`."""
        test = self.names.take(f"cfree-{motion.action}-{motion.index + 1}-{j + 1}")
        movable_type = self.stream_type(self.term_type(spec.movable), t.MOVABLE)
        conf_type = self.stream_type(self.term_type(spec.configuration), t.CONFIGURATION)
        for builtin in (movable_type, conf_type):
            self.type_preds.setdefault(builtin, self.names.take(builtin))
        motion.tests.append((test, movable_type, conf_type))
        reads: list = []
        movable = self.term(spec.movable, reads)
        pose = self.term(spec.configuration, reads)
        body = ["not", [test, trajectory, movable, pose]]
        types = [c for v in spec.variables if (c := self.type_condition(v.name, v.type))]
        names = [v.name for v in spec.variables] + [v for v, _ in reads]
        # a conditional obstacle blocks only where its condition holds
        condition = [] if spec.condition is None else [self.formula(spec.condition)]
        inner = ["and", *types, *[a for _, a in reads], *condition, body]
        return ["exists", names, inner] if names else inner

    def blocked(self, motion: Motion, parts: list) -> Sexp:
        trajectory, free, bodies = parts
        body = bodies[0] if len(bodies) == 1 else ["or", *bodies]
        return [motion.blocked, [trajectory, *free], ["and", [motion.traj, trajectory], body]]

    def fluent_obstacles(self, motion: Motion, constraint: t.MotionConstraint) -> None:
        """The fluent encoding reads each obstacle entry `(forall (?o - T) (?o (f ?o)))` or
        `(CONSTANT (f CONSTANT))` from the pose facts the stream is given."""
        own = variable_names([constraint.movable, *constraint.carried, constraint.start,
                              *constraint.waypoints])
        for spec in constraint.obstacles:
            if spec.condition is not None:
                self.unsupported(spec.span, "the fluent encoding cannot read an obstacle's "
                                 "`when` condition; use the derived encoding")
                continue
            bound = {v.name for v in spec.variables}
            conf = spec.configuration
            simple = isinstance(conf, t.FluentTerm) and all(
                isinstance(a, t.Obj) or (isinstance(a, t.Var) and a.name in bound)
                for a in conf.args) and (isinstance(spec.movable, t.Obj) or (
                    isinstance(spec.movable, t.Var) and spec.movable.name in bound))
            if not simple or variable_names(spec) & own - bound:
                self.unsupported(spec.span, "the fluent encoding reads obstacles only as "
                                 "`(?o (f ?o))` over quantified or constant arguments; use "
                                 "the derived encoding")
                continue
            predicate = self.preds[conf.function.name]
            if predicate not in motion.fluents:
                motion.fluents.append(predicate)
            args = [a.name if isinstance(a, t.Obj) else "?" for a in conf.args]
            slots = [[a.name for a in conf.args].index(spec.movable.name)
                     if isinstance(spec.movable, t.Var) else None]
            types = {v.name: list(v.type) for v in spec.variables}
            motion.obstacles.append({
                "predicate": predicate, "args": args, "movable_slot": slots[0],
                "movable": spec.movable.name if isinstance(spec.movable, t.Obj) else None,
                "types": types.get(getattr(spec.movable, "name", ""), [])})

    # ------------------------------------------------------------ effects

    def effects(self, action: t.Action, extra: list) -> Sexp:
        olds = self.equated(action)
        parts = [self.effect(e, extra, olds, top=True) for e in self.flat(action.effect)]
        return ["and", *parts]

    def flat(self, effect) -> list:
        if effect is None:
            return []
        if isinstance(effect, t.AndEff):
            return [e for p in effect.parts for e in self.flat(p)]
        return [effect]

    def equated(self, action: t.Action) -> dict:
        """Fluent term -> the term a top-level precondition conjunct equates it to."""
        found = {}
        pre = action.precondition
        parts = pre.parts if isinstance(pre, t.AndF) else (pre,) if pre is not None else ()
        for part in parts:
            if isinstance(part, t.Equals):
                for fluent, other in ((part.left, part.right), (part.right, part.left)):
                    if isinstance(fluent, t.FluentTerm) and not isinstance(other, t.FluentTerm):
                        found.setdefault(fluent, other)
        return found

    def effect(self, effect, reads: list, olds: dict, top: bool) -> Sexp:
        """At the top level, fluent terms read become action parameters (`reads`); inside a
        `forall` or `when` they become a conditional effect of their own."""
        if not top:
            local: list = []
            body = self.effect(effect, local, olds, top=True)
            if not local:
                return body
            return ["forall", [v for v, _ in local], when([a for _, a in local], body)]
        if isinstance(effect, t.AddEff):
            return [self.preds[effect.atom.predicate.name],
                    *[self.term(a, reads) for a in effect.atom.args]]
        if isinstance(effect, t.DelEff):
            return ["not", [self.preds[effect.atom.predicate.name],
                            *[self.term(a, reads) for a in effect.atom.args]]]
        if isinstance(effect, t.AssignEff):
            return self.assign(effect, reads, olds)
        if isinstance(effect, t.AndEff):
            return ["and", *[self.effect(p, reads, olds, top) for p in effect.parts]]
        if isinstance(effect, t.ForallEff):
            names = [v.name for v in effect.variables]
            types = [c for v in effect.variables if (c := self.type_condition(v.name, v.type))]
            body = self.effect(effect.body, reads, olds, top=False)
            return ["forall", names, when(types, body) if types else body]
        if isinstance(effect, t.WhenEff):
            return when([self.formula(effect.condition)],
                        self.effect(effect.body, reads, olds, top=False))
        return ["and"]

    def assign(self, effect: t.AssignEff, reads: list, olds: dict) -> Sexp:
        fluent = effect.fluent
        if fluent.function.is_numeric:
            if fluent.function.name == TOTAL_COST and effect.op == "increase" and isinstance(
                    effect.value, t.Num) and effect.value.value >= 0:
                self.costs = True
                return ["increase", ["total-cost"], effect.value.text]
            self.unsupported(effect.span, "PDDLStream takes numbers only as action costs, "
                             "`(increase (total-cost) N)` with N >= 0")
            return ["and"]
        args = [self.term(a, reads) for a in fluent.args]
        value = self.term(effect.value, reads)
        old = self.term(olds[fluent], reads) if fluent in olds else self.term(fluent, reads)
        predicate = self.preds[fluent.function.name]
        return ["and", ["not", [predicate, *args, old]], [predicate, *args, value]]

    # ------------------------------------------------------------ derived, init, geometry

    def derived(self, node: t.DerivedPredicate) -> Sexp:
        names = [v.name for v in node.variables]
        types = [c for v in node.variables if (c := self.type_condition(v.name, v.type))]
        return [self.preds[node.predicate.name], names, ["and", *types, self.formula(node.body)]]

    def init(self) -> list:
        facts: list = []
        for decl in self.task.all_objects.values():
            for ty in sorted(set().union(*(self.hierarchy.ancestors(x) for x in decl.type))):
                if ty in self.type_preds:
                    facts.append([self.type_preds[ty], decl.name])
        for value in self.task.init:
            target = value.target
            if isinstance(target, t.PredAtom):
                facts.append([self.preds[target.predicate.name], *[a.name for a in target.args]])
            elif target.function.is_numeric:
                if target.function.name != TOTAL_COST or value.value.value != 0:
                    self.unsupported(value.span, "PDDLStream takes numbers only as action "
                                     "costs, with `(= (total-cost) 0)`", True)
            else:
                facts.append([self.preds[target.function.name],
                              *[a.name for a in target.args], value.value.name])
        return facts

    def workspace(self) -> tuple[dict, dict[str, Path]]:
        """The map files the folder needs (copied next to problem.py)."""
        if not self.motions:
            return {"kind": "none"}, {}
        manifest = self.task.manifest
        space = getattr(manifest, "workspace", None)
        if space is None:
            self.unsupported(None, "motion constraints need the problem's map", True)
            return {}, {}
        if space.dimension == 3:
            mesh = Path(space.mesh)
            return ({"kind": "mesh", "file": "workspace" + mesh.suffix,
                     "bounds": [list(b) for b in space.bounds]},
                    {"workspace" + mesh.suffix: mesh})
        meta = space.metadata
        image = "map" + Path(meta.image).suffix
        return ({"kind": "map", "file": "map.yaml", "metadata": {
            "image": image, "resolution": meta.resolution, "origin": list(meta.origin),
            "negate": meta.negate, "occupied_thresh": meta.occupied_thresh,
            "free_thresh": meta.free_thresh, "mode": meta.mode}},
            {"map.yaml": Path(space.map_file or meta.image), image: Path(meta.image)})

    def geometry(self) -> dict:
        manifest = self.task.manifest
        if manifest is None or not self.motions:
            return {"configurations": {}, "movables": {}, "types": {}}
        movables = {}
        for decl in self.task.all_objects.values():
            if not self.hierarchy.is_movable(decl.type):
                continue
            geometry = manifest.geometry_for(decl.name,
                                             self.hierarchy.most_specific_first(decl.type[0]))
            if geometry is None:
                continue
            motion = geometry.motion
            if geometry.mesh:
                self.mesh_files[f"mesh-{decl.name}{Path(geometry.mesh).suffix}"] = \
                    Path(geometry.mesh)
            movables[decl.name] = {
                "footprint": [list(p) for p in geometry.footprint] if geometry.footprint
                else None,
                "mesh": f"mesh-{decl.name}{Path(geometry.mesh).suffix}" if geometry.mesh
                else None,
                "motion": [motion.model, motion.turning_radius] if motion else None,
                "grasp": list(geometry.grasp) if geometry.grasp else None}
        types = {d.name: sorted(set().union(*(self.hierarchy.ancestors(x) for x in d.type)))
                 for d in self.task.all_objects.values()}
        configurations = {name: list(values) for name, values in
                          manifest.configurations.items() if name in self.task.all_objects}
        return {"configurations": configurations, "movables": movables, "types": types}

    # ------------------------------------------------------------ texts

    def domain_text(self, actions: list, derived: list) -> str:
        predicates = [f"({p} ?x)" for p in self.type_preds.values()]
        for name, pred in self.preds.items():
            if name in self.task.predicates or name in self.task.derived:
                source = self.task.predicates.get(name) or self.task.derived[name].predicate
                predicates.append(f"({pred}" + "".join(f" ?a{i}" for i in
                                                       range(len(source.parameters))) + ")")
            else:
                arity = len(self.task.functions[name].parameters) + 1
                predicates.append(f"({pred}" + "".join(f" ?a{i}" for i in range(arity)) + ")")
        for m in self.motions:
            predicates += [f"({m.stream} {' '.join(m.inputs)} ?t)", f"({m.traj} ?t)"]
            predicates += [f"({test} ?t ?o ?p)" for test, _, _ in m.tests]
            if m.tests:
                predicates.append(f"({m.blocked} ?t" + "".join(
                    f" ?a{i}" for i in range(self.blocked_arity(m))) + ")")
        lines = [f"; written by `tampddl convert --to pddlstream` from {self.task.domain_file}",
                 f"(define (domain {self.task.domain_name})",
                 "  (:requirements :strips :equality :negative-preconditions "
                 ":disjunctive-preconditions :existential-preconditions "
                 ":universal-preconditions :conditional-effects :derived-predicates"
                 + (" :action-costs" if self.costs else "") + ")"]
        if self.task.constants:
            lines.append("  (:constants " + " ".join(self.task.constants) + ")")
        lines.append("  (:predicates\n    " + "\n    ".join(predicates) + ")")
        if self.costs:
            lines.append("  (:functions (total-cost))")
        for name, params, body in derived:
            lines.append(f"  (:derived ({name} {' '.join(params)})\n    {render(body)})")
        for name, params, pre, eff in actions:
            lines.append(f"  (:action {name}\n    :parameters ({' '.join(params)})\n"
                         f"    :precondition {render(pre)}\n    :effect {render(eff)})")
        return "\n".join(lines) + ")\n"

    def blocked_arity(self, motion: Motion) -> int:
        return next(len(p[1]) for m, p in self.blocked_parts if m is motion)

    def stream_text(self) -> str:
        lines = [f"; written by `tampddl convert --to pddlstream` ({self.encoding} encoding)",
                 f"(define (stream {self.task.domain_name})"]
        for m in self.motions:
            qs = [f"?q{i}" for i in range(m.waypoints + 1)]
            domain = [f"({self.type_preds[m.movable_type]} ?m)",
                      *[f"({self.type_preds[ty]} ?c{i})" for i, ty in
                        enumerate(m.carried_types)],
                      *[f"({self.type_preds[m.conf_type]} {q})" for q in qs],
                      *[render(atom) for atom in m.domain]]
            fluents = f"\n    :fluents ({' '.join(m.fluents)})" if m.fluents else ""
            inputs = " ".join(m.inputs)
            lines.append(f"  (:stream {m.stream}\n    :inputs ({inputs})\n"
                         f"    :domain (and {' '.join(domain)}){fluents}\n    :outputs (?t)\n"
                         f"    :certified (and ({m.traj} ?t) ({m.stream} {inputs} ?t)))")
            for test, movable_type, conf_type in m.tests:
                lines.append(
                    f"  (:stream {test}\n    :inputs (?t ?o ?p)\n"
                    f"    :domain (and ({m.traj} ?t) ({self.type_preds[movable_type]} ?o) "
                    f"({self.type_preds[conf_type]} ?p))\n"
                    f"    :certified ({test} ?t ?o ?p))")
        return "\n".join(lines) + ")\n"


def when(conditions: list, body: Sexp) -> Sexp:
    """`(when (and c..) body)`, one level: PDDL has no `when` inside a `when`."""
    if body and body[0] == "when":
        return ["when", ["and", *conditions, body[1]], body[2]]
    if body and body[0] == "forall" and body[2] and body[2][0] == "when":
        return ["forall", body[1], when(conditions, body[2])]
    return ["when", ["and", *conditions], body]


def render(node) -> str:
    """An s-expression as PDDL text."""
    if isinstance(node, str):
        return node
    if node and node[0] in ("exists", "forall") and isinstance(node[1], list):
        return f"({node[0]} ({' '.join(node[1])}) {render(node[2])})"
    return "(" + " ".join(render(x) for x in node) + ")"
