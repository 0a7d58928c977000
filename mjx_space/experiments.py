"""The experiments file's format: YAML with `defaults`, `experiments` (name -> keys, `extends:` another) and `studies`,
read into the mappings `config.make_config` validates, and `--set KEY=VALUE` read the same way. The schema itself is
`config`'s; this module only reads files (no JAX)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from mjx_space.config import Config, ConfigError, make_config

PACKAGE_FILE = Path(str(resources.files("mjx_space") / "experiments.yaml"))


def default_file() -> Path:
    """The experiments file used without --config: ./experiments.yaml if there is one, else the package's."""
    local = Path("experiments.yaml")
    return local if local.is_file() else PACKAGE_FILE


class DuplicateKey(yaml.YAMLError):
    """A mapping that names one key twice (YAML would keep the last silently): the key and both lines."""

    def __init__(self, key: Any, first: int, again: int):
        super().__init__(f"key '{key}' appears twice, at lines {first} and {again}")
        self.key, self.first, self.again = key, first, again


class Located(dict):
    """A YAML mapping that remembers the line of each of its keys (`lines`), so that a message can point at it."""

    lines: dict[str, int]


class _UniqueKeys(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a mapping that repeats a key (at any depth: experiments, settings, claims)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            line = key_node.start_mark.line + 1
            try:
                if key in seen and key != "<<":
                    raise DuplicateKey(key, seen[key], line)
                seen[key] = line
            except TypeError:  # an unhashable key: the base class says so
                break
        out = Located(super().construct_mapping(node, deep))
        out.lines = {str(k): v for k, v in seen.items()}
        return out

    def construct_located_map(self, node: yaml.MappingNode):
        """A mapping as a Located (PyYAML's own constructor would copy it into a plain dict)."""
        data = Located()
        data.lines = {}
        yield data
        value = self.construct_mapping(node)
        data.update(value)
        data.lines = value.lines


_UniqueKeys.add_constructor("tag:yaml.org,2002:map", _UniqueKeys.construct_located_map)


def read_yaml(text: str) -> Any:
    """YAML text as data, a repeated key refused (`DuplicateKey`, a `yaml.YAMLError`): the one reader of every file and
    `--set` value the package takes."""
    return yaml.load(text, Loader=_UniqueKeys)


def parse_set(items: list[str]) -> dict[str, Any]:
    """`KEY=VALUE` strings of the command line -> {key: value}, each value YAML (4, 3e-3, [nominal, static])."""
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set: expected KEY=VALUE, got {item!r}")
        if key.strip() in out:
            raise ConfigError(f"--set: key '{key.strip()}' is set twice")
        try:
            out[key.strip()] = read_yaml(text) if text.strip() else text
        except DuplicateKey as e:
            raise ConfigError(f"--set: the value of {key.strip()!r}: {e}") from None
        except yaml.YAMLError:
            raise ConfigError(f"--set: cannot read the value of {key.strip()!r}: {text!r}") from None
    return out


def load_experiments(path: Path | str | None = None, only: str | None = None) -> dict[str, dict[str, Any]]:
    """The experiments of a YAML file: {name: overrides}, `defaults` merged into each; with `only`, that one alone (so
    that an `extends:` cycle among others is not its error; a name the file lacks is left out)."""
    path = Path(path) if path is not None else default_file()
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except OSError as e:
        raise ConfigError(f"{path}: cannot read it ({e.strerror})") from None
    try:
        doc = read_yaml(text)
    except DuplicateKey as e:
        raise ConfigError(f"{path}: {e}: YAML would keep the last one silently; remove one") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: malformed YAML{at}: {getattr(e, 'problem', e)}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("experiments"), dict):
        raise ConfigError(f"{path}: expected a mapping with a key 'experiments' (name -> settings)")
    for key in doc:
        if key not in ("defaults", "experiments", "studies"):
            raise ConfigError(f"{path}: unknown top-level key '{key}' (accepted: defaults, experiments, studies)")
    defaults = doc.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise ConfigError(f"{path}: key 'defaults' must be a mapping of settings")
    raw, lines = {}, {}
    for name, settings in doc["experiments"].items():
        if settings is not None and not isinstance(settings, dict):
            raise ConfigError(f"{path}: experiment '{name}' must be a mapping of settings")
        raw[str(name)] = dict(settings or {})
        lines[str(name)] = {k: f"{path}:{n}" for k, n in getattr(settings, "lines", {}).items()}
    default_lines = {k: f"{path}:{n}" for k, n in getattr(defaults, "lines", {}).items()}
    own_file = path.resolve() == default_file().resolve()

    def located(keys: dict[str, Any], *origins: dict[str, str]) -> Located:
        """keys as a Located whose lines are 'FILE:LINE' of the last origin that names each key."""
        out = Located(keys)
        out.lines = {k: v for origin in origins for k, v in origin.items() if k in keys}
        return out

    def resolve(name: str, seen: tuple[str, ...]) -> Located:
        """An experiment's keys over those of the one it extends (of this file, else of the package's), defaults under
        all; each key's line where it was set."""
        own = dict(raw[name])
        base = own.pop("extends", None)
        if base is None:
            return located({**defaults, **own}, default_lines, lines[name])
        if not isinstance(base, str):
            raise ConfigError(f"{path}: experiment '{name}': extends must be an experiment's name, got {base!r}")
        if base in seen or base == name:
            raise ConfigError(
                f"{path}: experiment '{name}': extends must name another experiment, not a cycle "
                f"({' -> '.join((*seen, name, base))})"
            )
        if base in raw:
            under = resolve(base, (*seen, name))
            return located({**under, **own}, under.lines, lines[name])
        package = {} if own_file else load_experiments(default_file())
        if base in package:
            under = package[base]
            return located({**under, **defaults, **own}, getattr(under, "lines", {}), default_lines, lines[name])
        raise ConfigError(
            f"{path}: experiment '{name}': extends '{base}': no experiment of this file"
            f"{'' if own_file else ' or of the package'} (available: {', '.join(sorted(raw) + sorted(package))})"
        )

    return {name: resolve(name, ()) for name in raw if only is None or name == only}


def _names(path: Path) -> list[str]:
    """The experiment names a file defines (for a message), without resolving them."""
    doc = read_yaml(path.read_text())
    return [str(n) for n in doc["experiments"]]


def load_config(
    name: str,
    path: Path | str | None = None,
    overrides: dict[str, Any] | None = None,
    override_lines: dict[str, str] | None = None,
) -> Config:
    """The validated Config of experiment `name` in the YAML file at path (else `default_file()`), with overrides
    (from the command line, or from a file where override_lines gives a key's 'FILE:LINE'). A bad key's message names
    the file and line it was set at, or `--set`."""
    path = Path(path) if path is not None else default_file()
    experiments = load_experiments(path, only=name)
    if name not in experiments:
        raise ConfigError(f"{path}: no experiment '{name}' (available: {', '.join(_names(path))})")
    overrides, override_lines = overrides or {}, override_lines or {}
    where = f"{path}: experiment '{name}'"
    lines = {k: f"{at}: experiment '{name}'" for k, at in getattr(experiments[name], "lines", {}).items()}
    lines |= {k: f"{at}: an override of experiment '{name}'" for k, at in override_lines.items()}
    return make_config(
        {**experiments[name], **overrides},
        where=where,
        set_keys=frozenset(overrides) - set(override_lines),
        lines=lines,
    )
