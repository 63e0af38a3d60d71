"""What the command line does before a command runs, to start quickly.

UP's engine base class imports ConfigSpace at its top only to name `ConfigurationSpace` as the
type its `get_configuration_space` returns, and ConfigSpace imports scipy.stats: about 1.5 s
of every command that lowers to UP, for a class no command uses. `defer_configspace` puts a
stand-in in its place that imports the real package the first time a `ConfigurationSpace`
is made or any other name of it is read. Two limits, harmless while no command uses
ConfigSpace: a submodule imported through the stand-in (`import ConfigSpace.hyperparameters`)
loads without the package's `__init__`, and UP's modules keep the stand-in's
`ConfigurationSpace`, so `isinstance` against it fails for the real class's objects. Only the
command line installs it; a program that imports tampddl or UP itself gets the real package.

UP's model and plans import networkx at their tops (0.2-0.3 s) to name `nx.DiGraph` in
signatures and build graphs in two functions no command calls: `defer_networkx` lets those
modules import a stand-in (see its docstring)."""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import sys
import types
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

PACKAGE = "ConfigSpace"


def real_configspace() -> types.ModuleType:
    """The real package, imported now if only the stand-in was there."""
    if isinstance(sys.modules.get(PACKAGE), DeferredConfigSpace):
        del sys.modules[PACKAGE]
    return importlib.import_module(PACKAGE)


class ConfigurationSpace:
    """Named by UP's signatures; making one makes the real one."""

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        return real_configspace().ConfigurationSpace(*args, **kwargs)


class DeferredConfigSpace(types.ModuleType):
    """The stand-in module: `ConfigurationSpace` without importing, any other public name
    from the real package. It has the real package's spec, `__file__` and `__path__`, and
    no other dunder, because importing names from it (`__path__`) and `inspect` walking
    `sys.modules` (`__file__`) read those: reading them must not import."""

    ConfigurationSpace = ConfigurationSpace

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(real_configspace(), name)


def defer_configspace() -> None:
    """Install the stand-in, unless ConfigSpace is imported already or not installed."""
    spec = None if PACKAGE in sys.modules else importlib.util.find_spec(PACKAGE)
    if spec is None:
        return
    sys.modules[PACKAGE] = with_spec(DeferredConfigSpace(PACKAGE), spec)


StandIn = TypeVar("StandIn", bound=types.ModuleType)


def with_spec(stand_in: StandIn, spec: importlib.machinery.ModuleSpec) -> StandIn:
    """`stand_in` with the real package's spec, `__file__` and `__path__` (see the classes)."""
    stand_in.__spec__ = spec
    stand_in.__file__ = spec.origin
    stand_in.__path__ = list(spec.submodule_search_locations or [])
    return stand_in


# -- networkx ------------------------------------------------------------------------------

NETWORKX = "networkx"
# UP's modules that import networkx, each using it at import time only in annotations (the
# graphs are built inside functions): `generate_causal_graph`'s return type, the type of
# `PartialOrderPlan`'s `_graph` argument; the ANML reader sorts its types with a graph.
# unified_planning.plot imports matplotlib anyway: not here.
NETWORKX_IMPORTERS = frozenset({
    "unified_planning.io.anml_reader",
    "unified_planning.model.problem",
    "unified_planning.plans.sequential_plan",
    "unified_planning.plans.partial_order_plan",
})


class DeferredNetworkxName:
    """A name read from the stand-in while a module imports (`nx.DiGraph` in an annotation):
    calling it, reading its attributes, subclassing it or testing `isinstance` against it
    uses the real object, importing networkx then."""

    def __init__(self, name: str) -> None:
        self._name = name

    def resolve(self) -> Any:
        return getattr(real_networkx(), self._name)

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self.resolve()(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.resolve(), name)

    def __instancecheck__(self, instance: Any) -> bool:
        return isinstance(instance, self.resolve())

    def __subclasscheck__(self, subclass: type) -> bool:
        return issubclass(subclass, self.resolve())

    def __mro_entries__(self, bases: tuple) -> tuple:
        return (self.resolve(),)

    def __repr__(self) -> str:
        return f"{NETWORKX}.{self._name}"


class DeferredNetworkx(types.ModuleType):
    """The stand-in module. While a module of `NETWORKX_IMPORTERS` imports, a name read from
    it is a `DeferredNetworkxName`; afterwards it is the real package's, imported then. It has
    the real package's spec, `__file__` and `__path__`, as `DeferredConfigSpace`; other
    dunders are missing while it is in `sys.modules` (the import system and `inspect` probe
    them), the real package's afterwards (`nx.__version__`)."""

    def __getattr__(self, name: str) -> Any:
        if sys.modules.get(NETWORKX) is self:  # a module of NETWORKX_IMPORTERS is importing
            if name.startswith("__"):
                raise AttributeError(name)
            return DeferredNetworkxName(name)
        return getattr(real_networkx(), name)


_stand_in: DeferredNetworkx | None = None
_importers: list[types.ModuleType] = []  # the modules that imported the stand-in


def real_networkx() -> types.ModuleType:
    """The real package, imported now if needed; the modules that imported the stand-in
    hold the real package from then on."""
    if sys.modules.get(NETWORKX) is _stand_in:
        del sys.modules[NETWORKX]
    real = importlib.import_module(NETWORKX)
    for module in _importers:
        for name, value in list(vars(module).items()):
            if value is _stand_in:
                setattr(module, name, real)
    _importers.clear()
    return real


@contextmanager
def networkx_stand_in(module: types.ModuleType) -> Iterator[None]:
    """`import networkx` gives the stand-in while `module` is executed, unless networkx is
    imported already; after, `sys.modules` has no networkx, the real one or the stand-in."""
    if _stand_in is None or sys.modules.get(NETWORKX, _stand_in) is not _stand_in:
        yield  # the real package is imported: nothing to defer
        return
    installed = NETWORKX not in sys.modules  # else an importer being executed installed it
    sys.modules[NETWORKX] = _stand_in
    _importers.append(module)
    try:
        yield
    finally:
        if installed and sys.modules.get(NETWORKX) is _stand_in:
            del sys.modules[NETWORKX]


class StandInLoader:
    """Executes a module of `NETWORKX_IMPORTERS` with its own loader, inside the stand-in's
    window; anything else of the loader (`get_source` for tracebacks) is the loader's. Not an
    `importlib.abc.Loader`: importing that module imports importlib.resources and pathlib
    (15 ms of `--help`); the import system needs only the two methods."""

    def __init__(self, loader: Any) -> None:
        self.loader = loader

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType | None:
        return self.loader.create_module(spec)

    def exec_module(self, module: types.ModuleType) -> None:
        with networkx_stand_in(module):
            self.loader.exec_module(module)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.loader, name)


class StandInFinder:
    """Finds the modules of `NETWORKX_IMPORTERS` as the path finder does, with `StandInLoader`."""

    def find_spec(self, name: str, path: Any, target: Any = None) -> Any:
        if name not in NETWORKX_IMPORTERS:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path, target)
        if spec is not None and spec.loader is not None:
            spec.loader = StandInLoader(spec.loader)
        return spec


def defer_networkx() -> None:
    """Let UP's modules that import networkx (`NETWORKX_IMPORTERS`) import a stand-in, unless
    networkx is imported already, not installed, or one of them is imported already.

    Only those modules get the stand-in, only while they are executed: any other `import
    networkx`, before or after, gets the real package. A name they read from it at import time
    (annotations) is a `DeferredNetworkxName`, one they read later (graphs built in
    functions) the real package's, which replaces the stand-in in their globals. Limits, none
    reached by UP 1.3: such an annotation stays a `DeferredNetworkxName` (it is not equal
    to `networkx.DiGraph`, `typing.get_type_hints` shows it; `isinstance` against it works);
    a module they import that imports networkx gets the stand-in too, and keeps it (each use
    goes to the real package); a networkx submodule imported during their import loads
    without the package's `__init__`. A program that imports tampddl or UP itself gets the
    real package: only the command line calls this."""
    global _stand_in
    if (NETWORKX in sys.modules or _stand_in is not None
            or any(name in sys.modules for name in NETWORKX_IMPORTERS)):
        return
    spec = importlib.util.find_spec(NETWORKX)
    if spec is None:
        return
    _stand_in = with_spec(DeferredNetworkx(NETWORKX), spec)
    sys.meta_path.insert(0, StandInFinder())


# Commands whose module imports `tampddl.solve`, whose import registers the engines with UP's
# factory, building UP's environment there if it is not yet built.
BUILD_ENGINES_FIRST = {"solve"}


def build_engine_factory() -> None:
    """Build UP's environment (and its engine factory) now, from a shallow stack. The factory
    looks for its configuration file with `inspect.stack()`, which looks up the module of
    every frame: built inside the nested imports of a command's module, that took 0.1-0.3 s
    (each of the import machinery's frames walks `sys.modules`). The file found is the same:
    the factory looks in the parents of the outermost frame's file and in the home directory."""
    from unified_planning.environment import get_environment

    get_environment()
