"""What the command line does before a command runs, to start quickly.

UP's engine base class imports ConfigSpace at its top only to name `ConfigurationSpace` as the
type its `get_configuration_space` returns, and ConfigSpace imports scipy.stats: about 1.5 s
of every command that lowers to UP, for a class no command uses. `defer_configspace` puts a
stand-in in its place that imports the real package the first time a `ConfigurationSpace`
is made or any other name of it is read. Two limits, harmless while no command uses
ConfigSpace: a submodule imported through the stand-in (`import ConfigSpace.hyperparameters`)
loads without the package's `__init__`, and UP's modules keep the stand-in's
`ConfigurationSpace`, so `isinstance` against it fails for the real class's objects. Only the
command line installs it; a program that imports tampddl or UP itself gets the real package."""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from typing import Any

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
    stand_in = DeferredConfigSpace(PACKAGE)
    stand_in.__spec__ = spec
    stand_in.__file__ = spec.origin
    stand_in.__path__ = list(spec.submodule_search_locations or [])
    sys.modules[PACKAGE] = stand_in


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
