"""Typed, validated configuration: how one is built.

A configuration is built from a preset, then a YAML or TOML file, then ``--set
dotted.key=value`` overrides, each merged over the last; the result is validated once,
against the schema (:mod:`baitball.parameters`, whose names this module re-exports) and
the world's geometry (:func:`baitball.world.check`). Errors are raised as
:class:`ConfigError` with one line naming the field.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from .errors import ConfigError, printable, short, shown  # noqa: F401  (ConfigError: also importable from here)
from .parameters import *  # noqa: F401,F403  (the schema, importable from here)
from .parameters import Config
from .storage import read_regular
from .world import check

PRESETS_DIR = Path(__file__).parent / "presets"


# -- building ---------------------------------------------------------------------------

def preset_names() -> list[str]:
    """Names of the bundled presets."""
    return sorted(p.stem for p in PRESETS_DIR.glob("*.yaml"))


class _UniqueKeyLoader(yaml.SafeLoader):
    """The safe loader, refusing a key given twice in one mapping.

    Plain YAML keeps the last value silently: a second ``sim:`` section would drop
    the first one's settings without a word.
    """


def _unique_map(loader: _UniqueKeyLoader, node: yaml.MappingNode):
    seen = set()
    for key_node, _ in node.value:
        if isinstance(key_node, yaml.ScalarNode):
            # two merge keys (<<) in one mapping: YAML would let the later win silently
            key = "<<" if key_node.tag == "tag:yaml.org,2002:merge" \
                else loader.construct_object(key_node)
            if isinstance(key, (dict, list, set)):
                continue  # unhashable: the constructor refuses it
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    "while reading a mapping", node.start_mark,
                    f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
    yield from yaml.SafeLoader.construct_yaml_map(loader, node)


_UniqueKeyLoader.add_constructor("tag:yaml.org,2002:map", _unique_map)
# YAML 1.1 reads 1e-3 (no dot) as a string; 1.2 and every user read it as a number
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


#: Most nodes of a YAML document once its aliases are expanded: a written file of
#: MAX_CONFIG_BYTES holds fewer; an alias bomb of a few kB would expand to billions
MAX_YAML_NODES = 200_000
#: Deepest nesting of a YAML document (a configuration is four levels deep)
MAX_YAML_DEPTH = 64
#: Longest integer in a YAML document [characters]: a seed of 128 bits has 39 digits;
#: Python refuses to read one of more than 4300
MAX_INT_DIGITS = 100


class _BoundedLoader(_UniqueKeyLoader):
    """The config loader, bounded: it composes the document's node graph (aliases are
    shared nodes there, nothing expanded yet), counts the nodes the graph stands for
    and refuses, before constructing anything, more than :data:`MAX_YAML_NODES`, a
    depth over :data:`MAX_YAML_DEPTH` or an alias inside itself."""

    def compose_node(self, parent, index):
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f"nested deeper than {MAX_YAML_DEPTH} levels",
                    self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self):
        node = super().compose_document()
        _check_expansion(node)
        return node

    def construct_yaml_int(self, node):
        if len(node.value) > MAX_INT_DIGITS:
            raise yaml.constructor.ConstructorError(
                None, None, f"an integer of {len(node.value)} characters, more than "
                f"{MAX_INT_DIGITS}", node.start_mark)
        return super().construct_yaml_int(node)


_BoundedLoader.add_constructor("tag:yaml.org,2002:int", _BoundedLoader.construct_yaml_int)


def _check_expansion(root) -> None:
    """Refuse a node graph that expands to more than MAX_YAML_NODES nodes, deeper than
    MAX_YAML_DEPTH, or holds a cycle; each node is visited once (sizes memoised)."""
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    on_path: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if isinstance(node, yaml.ScalarNode):
            size[key], depth[key] = 1, 1
            continue
        kids = [k for pair in node.value for k in pair] \
            if isinstance(node, yaml.MappingNode) else list(node.value)
        if done:
            on_path.discard(key)
            size[key] = 1 + sum(size[id(k)] for k in kids)
            depth[key] = 1 + max((depth[id(k)] for k in kids), default=0)
            if size[key] > MAX_YAML_NODES or depth[key] > MAX_YAML_DEPTH:
                what = (f"more than {MAX_YAML_NODES:,} values once its aliases are "
                        "expanded" if size[key] > MAX_YAML_NODES else
                        f"nested deeper than {MAX_YAML_DEPTH} levels through its aliases")
                raise yaml.composer.ComposerError(None, None, what, node.start_mark)
            continue
        if key in size:
            continue
        if key in on_path:
            raise yaml.composer.ComposerError(None, None, "an alias refers to the node "
                                              "that holds it", node.start_mark)
        on_path.add(key)
        stack.append((node, True))
        stack.extend((k, False) for k in kids if id(k) not in size)


def yaml_load(text: str) -> Any:
    """YAML text through the loader of config files: safe, duplicate keys refused, and
    bounded (:class:`_BoundedLoader`) before anything is built."""
    return yaml.load(text, Loader=_BoundedLoader)


#: Largest config file read [bytes]; a config is a few kB.
MAX_CONFIG_BYTES = 1 << 20


def read_mapping(path: Path, kind: str = "config file") -> dict[str, Any]:
    """Read a YAML or TOML ``kind`` of file into a mapping (safe loaders only).

    Refuses, with one line naming the file, what is not a small regular UTF-8 file of a
    non-empty mapping; YAML keys given twice in one mapping are refused too.
    """
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{path}: is a directory, not a {kind}")
    if not os.path.exists(path):
        raise ConfigError(f"{path}: no such file")
    # a device or a pipe (/dev/zero, a FIFO) is refused, never read for ever
    raw = read_regular(path, MAX_CONFIG_BYTES, ConfigError, f"a {kind}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file (invalid UTF-8)") from None
    if path.suffix.lower() == ".toml":
        try:
            data = tomllib.loads(text)
        except RecursionError:
            raise ConfigError(f"{path}: nested too deeply for a {kind}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: malformed TOML ({printable(str(exc)[:160])})") from None
        except ValueError:  # an integer past Python's 4300 digits
            raise ConfigError(f"{path}: malformed TOML (an integer too long to read)") from None
    else:
        try:
            data = yaml_load(text)
        except RecursionError:
            raise ConfigError(f"{path}: nested too deeply for a {kind}") from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f" at line {mark.line + 1}" if mark is not None else ""
            problem = getattr(exc, "problem", None)
            why = f" ({printable(' '.join(str(problem).split())[:160])})" if problem else ""
            raise ConfigError(f"{path}: malformed YAML{where}{why}") from None
    if data is None or data == {}:
        # also a TOML file or a YAML file of comments only: most likely the wrong file
        raise ConfigError(f"{path}: empty {kind}")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must hold a mapping of sections, got {type(data).__name__}")
    return data


def merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` merged into a copy of ``base``, nested mappings key by key."""
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = v
    return out


def parse_override(item: str) -> tuple[list[str], Any]:
    """Parse ``dotted.key=value``; the value is read as a YAML scalar or list."""
    if "=" not in item:
        raise ConfigError(f"--set {short(item)}: expected KEY=VALUE")
    key, _, text = item.partition("=")
    key = key.strip()
    if not key or any(not p for p in key.split(".")):
        raise ConfigError(f"--set {short(item)}: empty key")
    try:
        value = yaml_load(text) if text.strip() else text
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or "malformed YAML"
        raise ConfigError(f"--set {shown(key)}: cannot parse value {short(text)} "
                          f"({printable(' '.join(str(problem).split())[:160])})") from None
    except RecursionError:
        raise ConfigError(f"--set {shown(key)}: cannot parse value {short(text)}") from None
    return key.split("."), value


def nest(key: str | list[str], value: Any) -> dict[str, Any]:
    """``{"a": {"b": value}}`` for the dotted key ``"a.b"`` (or the path ``["a", "b"]``),
    ready for :func:`merge`; an empty part is a :class:`ConfigError`."""
    path = key.split(".") if isinstance(key, str) else list(key)
    if not path or any(not p for p in path):
        raise ConfigError(f"{short('.'.join(map(str, path)))}: empty key")
    for part in reversed(path):
        value = {part: value}
    return value


# the offending value (and a key the user wrote) is quoted shortly (errors.short): a
# long list would otherwise print megabytes on the "one line" of the error
_MAX_ERRORS = 5


def format_error(exc: ValidationError, prefix: str = "") -> str:
    """A pydantic error as one line: each problem's dotted location (after ``prefix``)
    and message, the offending value quoted short, at most five problems."""
    parts = []
    errors = exc.errors()
    for err in errors[:_MAX_ERRORS]:
        loc = ".".join(shown(p) for p in map(str, err["loc"]))
        loc = prefix + loc if loc else prefix.rstrip(".")
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "value_error":
            msg = msg.removeprefix("Value error, ")
        elif "input" in err and err["type"] != "missing":
            msg = f"{msg} (got {short(err['input'])})"
        parts.append(f"{loc}: {msg}" if loc else msg)
    if len(errors) > _MAX_ERRORS:
        parts.append(f"and {len(errors) - _MAX_ERRORS} more")
    return "; ".join(parts)


_format_error = format_error


def validate(data: dict[str, Any]) -> Config:
    """Validate a nested mapping into a :class:`Config`, raising :class:`ConfigError`;
    the world's geometry too (:func:`baitball.world.check`)."""
    try:
        cfg = Config.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_error(exc)) from None
    except RecursionError:
        raise ConfigError("the configuration is nested too deeply") from None
    check(cfg)
    return cfg


def load_config(preset: str | None = "paper", path: str | Path | None = None,
                overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Build a validated configuration.

    Parameters
    ----------
    preset : str or None
        Name of a bundled preset (``paper``); None starts from the model defaults.
    path : path-like, optional
        A YAML (``.yaml``/``.yml``) or TOML (``.toml``) file merged over the preset.
    overrides : sequence of str
        ``dotted.key=value`` items merged last.
    """
    data: dict[str, Any] = {}
    if preset is not None:
        if preset not in preset_names():
            raise ConfigError(f"--preset {preset!r}: unknown preset (known: "
                              f"{', '.join(preset_names())})")
        data = read_mapping(PRESETS_DIR / f"{preset}.yaml")
    if path is not None:
        data = merge(data, read_mapping(Path(path)))
    for item in overrides:
        keys, value = parse_override(item)
        data = merge(data, nest(keys, value))
    return validate(data)


def to_dict(cfg: Config) -> dict[str, Any]:
    """The resolved configuration as plain data, with MODEL.md's key names."""
    return cfg.model_dump(mode="json", by_alias=True)


def dump_yaml(cfg: Config) -> str:
    """The resolved configuration as YAML text (loads back to the same Config)."""
    return yaml.safe_dump(to_dict(cfg), sort_keys=False)

