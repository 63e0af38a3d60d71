"""The type hierarchy: declared types, the built-ins, subtype tests over `either` unions."""

from __future__ import annotations

import functools
from dataclasses import dataclass

from tampddl.check.task import (
    CONFIGURATION, MOVABLE, NUMBER, OBJECT, UNKNOWN, TypeDecl, TypeExpr,
)


@dataclass(frozen=True)
class TypeHierarchy:
    types: dict[str, TypeDecl]

    def __hash__(self) -> int:
        return id(self)

    def __contains__(self, name: str) -> bool:
        return name in self.types

    def parents(self, name: str) -> tuple[str, ...]:
        decl = self.types.get(name)
        if decl is None:
            return ()
        if decl.either_parents:
            return decl.either_parents
        return (decl.parent,) if decl.parent else ()

    @functools.cache
    def ancestors(self, name: str) -> frozenset[str]:
        """`name` and every type above it (`object` included). Cycles were cut by the checker."""
        seen = {name}
        frontier = [name]
        while frontier:
            for parent in self.parents(frontier.pop()):
                if parent not in seen:
                    seen.add(parent)
                    frontier.append(parent)
        return frozenset(seen)

    def is_subtype(self, name: str, of: str) -> bool:
        return of in (OBJECT, UNKNOWN) or name == UNKNOWN or of in self.ancestors(name)

    def fits(self, actual: TypeExpr, expected: TypeExpr) -> bool:
        """Every member of `actual` is a subtype of some member of `expected`."""
        if actual == expected:  # the usual case, and cheap
            return True
        return all(any(self.is_subtype(a, e) for e in expected) for a in actual)

    def overlaps(self, left: TypeExpr, right: TypeExpr) -> bool:
        """Some object could have both types (for `=` between terms)."""
        return any(self.is_subtype(a, b) or self.is_subtype(b, a) for a in left for b in right)

    @staticmethod
    def is_unknown(expr: TypeExpr) -> bool:
        """Typed with an undeclared type, already reported: check nothing more about it."""
        return UNKNOWN in expr

    def is_movable(self, expr: TypeExpr) -> bool:
        return bool(expr) and all(MOVABLE in self.ancestors(t) for t in expr)

    def is_configuration(self, expr: TypeExpr) -> bool:
        return bool(expr) and all(CONFIGURATION in self.ancestors(t) for t in expr)

    def most_specific_first(self, name: str) -> list[str]:
        """`name`, then its ancestors by distance (for geometry inherited from types)."""
        order, frontier = [name], [name]
        while frontier:
            next_frontier = []
            for current in frontier:
                for parent in self.parents(current):
                    if parent not in order:
                        order.append(parent)
                        next_frontier.append(parent)
            frontier = next_frontier
        return order


def describe(expr: TypeExpr) -> str:
    if expr == (NUMBER,):
        return "a number"
    if len(expr) == 1:
        return f"`{expr[0]}`"
    return "`(either " + " ".join(expr) + ")`"
