"""Bring your own: the registries of networks, explorations, worlds and measures, and the loading of plugins.

A plugin is a Python file or an importable module that registers components when it is imported:

    from mjx_space.plugins import register

    @register("measure", "spread")
    def spread(h, p, grid_m):
        return {"spread": h.std()}

A plugin shipped as a pip package declares its module in the entry point group `mjx_space.plugins`
(`[project.entry-points."mjx_space.plugins"] mylab = "mylab.plugins"` in its pyproject.toml): once installed, its
components are found by name without a config listing it (`installed`), and results.json records the package.

A config names its plugins under `plugins` and picks components by name (`network`, `modes`, `world`, `measures`).
Today's components are registered the same way by the modules that define them (`model`, `explore`, `builtin_worlds`,
`measures`); their names are known here without importing them, so that `mjx_space.config` can validate a config without
JAX. This module imports no JAX and nothing of the package but `choices`.

The types a component receives and gives are in `mjx_space.types` (docs/extending.md): for a type checker, `register` is
typed per kind (a measure must be a `MeasureFn`, an exploration an `ExplorationFn`, a network a `Network` whose `make`
gives a `NetworkModule`, `NetworkBase` a documented Flax base, a world a `World` of a `SampleFn` and a `SenseFn`); mypy
then checks a plugin (`examples/template.py`). `mjx_space.precheck` tries the chosen components at the run's sizes
before a sweep does any work."""

from __future__ import annotations

import argparse
import hashlib
import importlib
import importlib.util
import sys
from collections.abc import Callable
from importlib.metadata import entry_points
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TypeVar, overload

from mjx_space.choices import first_line

if TYPE_CHECKING:
    from mjx_space.types import ExplorationFn, MeasureFn, Network, Objective, World

GROUP = "mjx_space.plugins"
KINDS = ("network", "exploration", "world", "measure", "objective")
BUILT_IN = {
    "network": ("predictor",),
    "exploration": ("nominal", "static", "dynamic"),
    "world": ("room", "ether"),
    "measure": (),
    "objective": ("predict", "untrained", "shuffled", "motor_autoencoder", "no_context", "sensory_autoencoder"),
}
_HOME = {
    "network": "mjx_space.model",
    "exploration": "mjx_space.explore",
    "world": "mjx_space.builtin_worlds",
    "measure": "mjx_space.measures",
    "objective": "mjx_space.objectives",
}
_REGISTRY: dict[str, dict[str, Any]] = {kind: {} for kind in KINDS}
_LOADED: dict[str, dict[str, str]] = {}
_INSTALLED: dict[str, dict[str, str]] | None = None
_ORIGIN: dict[tuple[str, str], str] = {}
_LOADING: list[str] = []
_MODULE_DOC: dict[str, str] = {}  # a loaded plugin's module docstring, the doc of a component that has none


M = TypeVar("M", bound="MeasureFn")
E = TypeVar("E", bound="ExplorationFn")
N = TypeVar("N", bound="Network")
W = TypeVar("W", bound="World")
J = TypeVar("J", bound="Objective")


class PluginError(ValueError):
    """A plugin that cannot be imported, a name that is not registered, or a component that breaks its protocol."""


@overload
def register(kind: Literal["measure"], name: str) -> Callable[[M], M]: ...
@overload
def register(kind: Literal["exploration"], name: str) -> Callable[[E], E]: ...
@overload
def register(kind: Literal["network"], name: str) -> Callable[[N], N]: ...
@overload
def register(kind: Literal["world"], name: str) -> Callable[[W], W]: ...
@overload
def register(kind: Literal["objective"], name: str) -> Callable[[J], J]: ...
@overload
def register(kind: str, name: str) -> Callable[[Any], Any]: ...


def register(kind: str, name: str) -> Callable[[Any], Any]:
    """A decorator that registers a component of `kind` under `name` (a name already taken by another component is
    refused)."""
    if kind not in KINDS:
        raise PluginError(f"register: kind must be one of {', '.join(KINDS)}, got {kind!r}")
    if not isinstance(name, str) or not name.isidentifier():
        raise PluginError(f"register: a {kind}'s name must be an identifier, got {name!r}")

    def add(component: Any) -> Any:
        old = _REGISTRY[kind].get(name)
        same = (
            old is not None
            and getattr(old, "__qualname__", None) == getattr(component, "__qualname__", None)
            and getattr(old, "__module__", None) == getattr(component, "__module__", None)
        )
        if name in BUILT_IN[kind] and not (old is not None and same) and not _home_loading(kind):
            raise PluginError(f"register: '{name}' is a built-in {kind}'s name: give yours another")
        if old is not None and not same:
            raise PluginError(f"register: the {kind} name '{name}' is taken by another plugin's {kind}")
        _REGISTRY[kind][name] = component
        if _LOADING:
            _ORIGIN[kind, name] = _LOADING[-1]
        return component

    return add


def _home_loading(kind: str) -> bool:
    """Whether the package's module of `kind` is registering its built-ins (the one place their names may be used)."""
    frame = sys._getframe(2)
    return frame.f_globals.get("__name__") == _HOME[kind]


def names(kind: str) -> tuple[str, ...]:
    """Every name a config may pick for `kind`: the built-in ones, then those registered by plugins."""
    return BUILT_IN[kind] + tuple(n for n in _REGISTRY[kind] if n not in BUILT_IN[kind])


def known(kind: str, name: str) -> bool:
    """Whether a config may pick `name` for `kind`: a built-in, a loaded plugin's, or an installed plugin's (loaded
    then)."""
    if name in names(kind):
        return True
    installed()
    return name in names(kind)


def get(kind: str, name: str) -> Any:
    """The component registered as `name` (importing the built-ins' module or the installed plugins)."""
    if name in BUILT_IN[kind] and name not in _REGISTRY[kind]:
        importlib.import_module(_HOME[kind])
    if name not in _REGISTRY[kind]:
        installed()
    if name not in _REGISTRY[kind]:
        raise PluginError(f"no {kind} named '{name}' (registered: {', '.join(names(kind)) or 'none'})")
    return _REGISTRY[kind][name]


def _source(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def installed() -> dict[str, dict[str, str]]:
    """Import (once) every plugin installed as a pip package, the entry points of group `mjx_space.plugins`; their
    records by entry point: name, package and version, file, sha256 of its source (PluginError, one line, if one cannot
    import)."""
    global _INSTALLED
    if _INSTALLED is not None:
        return _INSTALLED

    found = {}
    for ep in sorted(entry_points(group=GROUP), key=lambda e: e.name):
        package = f"{ep.dist.name} {ep.dist.version}" if ep.dist is not None else "unknown package"
        key = f"{ep.name} = {ep.value}"
        _LOADING.append(key)
        try:
            module = importlib.import_module(ep.module)
        except Exception as e:  # a package may fail in any way: say which and how, in one line
            raise PluginError(
                f"installed plugin '{ep.name}' ({package}, entry point group {GROUP}): cannot import {ep.module} "
                f"({first_line(e)}); fix or uninstall that package"
            ) from None
        finally:
            _LOADING.pop()
        path = Path(module.__file__)
        found[key] = {"plugin": key, "package": package, "file": str(path), "sha256": _source(path)}
    _INSTALLED = found
    return found


def load(plugin: str) -> dict[str, str]:
    """Import one plugin (a .py file's path, or a module's dotted name) once; its record: name, file, sha256 of its
    source."""
    if plugin in _LOADED:
        return _LOADED[plugin]
    _LOADING.append(plugin)
    try:
        if plugin.endswith(".py"):
            path = Path(plugin).resolve()
            if not path.is_file():
                raise PluginError(f"plugins: {plugin}: no such file")
            name = f"mjx_space_plugin_{path.stem}_{hashlib.sha256(str(path).encode()).hexdigest()[:8]}"
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            spec.loader.exec_module(module)
        else:
            module = importlib.import_module(plugin)
            path = Path(module.__file__)
    except PluginError:
        raise
    except Exception as e:  # a plugin may fail in any way: say which and how, in one line
        raise PluginError(f"plugins: {plugin}: cannot import it ({first_line(e)})") from None
    finally:
        _LOADING.pop()
    _LOADED[plugin] = {"plugin": plugin, "file": str(path), "sha256": _source(path)}
    _MODULE_DOC[plugin] = " ".join((module.__doc__ or "").strip().split("\n\n")[0].split())
    return _LOADED[plugin]


def records(plugins: tuple[str, ...], chosen: tuple[tuple[str, str], ...] = ()) -> list[dict[str, str]]:
    """What results.json records of a config's plugins: each one's name, file and source hash (imported if need be),
    then each installed plugin that registered one of the `chosen` (kind, name) components, with its package."""
    out = [load(p) for p in plugins]
    from_installed = {_ORIGIN.get(c) for c in chosen} & set(_INSTALLED or {})
    return out + [(_INSTALLED or {})[key] for key in sorted(from_installed)]


def _doc(component: Any) -> str:
    """A component's summary: its own docstring's first paragraph on one line, or its function's (a partial's, a
    Network's make, a World's sample or sense), an Objective's doc, else its class's description."""
    if isinstance(getattr(component, "doc", None), str) and component.doc:
        return " ".join(component.doc.split())
    for obj in (
        getattr(component, "func", None),
        component,
        getattr(component, "make", None),
        getattr(component, "sample", None),
        getattr(component, "sense", None),
    ):
        doc = getattr(obj, "__doc__", None) if obj is not None else None
        if doc and doc != type(obj).__doc__ and not doc.startswith(("partial(", "Network(", "World(")):
            return " ".join(doc.strip().split("\n\n")[0].split())
    return ""


def listing(plugins: tuple[str, ...] = ()) -> str:
    """Every registered component, kind by kind, with its one-line doc: the built-ins, then those of `plugins`."""
    for plugin in plugins:
        load(plugin)
    installed()
    for kind in KINDS:
        importlib.import_module(_HOME[kind])
    lines = []
    for kind in KINDS:
        lines.append(f"{kind}:")
        for name in names(kind):
            source = _ORIGIN.get((kind, name), "")
            origin = (_INSTALLED or {}).get(source)
            if name in BUILT_IN[kind]:
                where = "built-in"
            elif origin:
                where = f"installed: {origin['package']}, {origin['file']}"
            elif source in _LOADED:
                where = f"plugin: {_LOADED[source]['file']}"
            else:
                where = getattr(_REGISTRY[kind][name], "__module__", "") or "plugin"
            doc = _doc(_REGISTRY[kind][name]) or _MODULE_DOC.get(source, "")
            lines.append(f"  {name:<14} {doc or '-'}  [{where}]")
        if not names(kind):
            lines.append("  (none registered)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """`python -m mjx_space.plugins [PLUGIN ...]`: list what is registered (exit 2, one line, if a plugin fails)."""

    parser = argparse.ArgumentParser(prog="python -m mjx_space.plugins", description=main.__doc__)
    parser.add_argument("plugins", nargs="*", help="plugin files (.py) or modules to load first")
    args = parser.parse_args(argv)
    try:
        print(listing(tuple(args.plugins)))
    except PluginError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # the registry is the imported module's, not this __main__ copy's
    from mjx_space.plugins import main as _main

    sys.exit(_main())
