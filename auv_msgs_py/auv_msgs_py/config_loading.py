"""Typed, validated YAML configuration: one loader for vehicle, scenario and node parameter files.

Every error names the offending field by its dotted path (``vehicle.inertia.Ixx``) so a node that
is given a bad file stops at start with a message a user can act on.
"""
from __future__ import annotations

import dataclasses
import math
import os
import sys
import types
import typing
from pathlib import Path
from typing import Any, Mapping, Sequence, TypeVar

import yaml

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration file or parameter set is invalid; ``field`` is the dotted path at fault."""

    def __init__(self, field: str, problem: str, source: str | os.PathLike[str] | None = None):
        self.field = field
        self.problem = problem
        self.source = str(source) if source is not None else None
        where = f"{self.source}: " if self.source else ""
        super().__init__(f"{where}field '{field}': {problem}")


def load_yaml_mapping(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a YAML file whose top level must be a mapping; errors become ConfigError."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError("<file>", f"cannot read: {exc.strerror or exc}", p) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError("<file>", f"not valid YAML{at}: {getattr(exc, 'problem', exc)}", p) from None
    if not isinstance(data, dict):
        raise ConfigError("<root>", f"expected a mapping, got {type(data).__name__}", p)
    return data


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _convert(value: Any, tp: Any, field: str) -> Any:
    """Convert a YAML value to the annotated type ``tp`` or raise ConfigError naming ``field``."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if tp is Any:
        return value
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        options = [a for a in args if a is not type(None)]
        if len(options) == 1:  # Optional[X]: X's own error, with its nested field
            return _convert(value, options[0], field)
        errors = []
        for arg in (a for a in args if a is not type(None)):
            try:
                return _convert(value, arg, field)
            except ConfigError as exc:
                errors.append(exc.problem)
        raise ConfigError(field, "; ".join(errors))
    if origin is typing.Literal:
        if value not in args:
            raise ConfigError(field, f"must be one of {list(args)}, got {value!r}")
        return value
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise ConfigError(field, f"expected a mapping, got {type(value).__name__}")
        return build_dataclass(tp, value, prefix=field)
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(field, f"expected a list, got {type(value).__name__}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ConfigError(field, f"expected {len(args)} items, got {len(value)}")
            return tuple(_convert(v, a, f"{field}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
        item_tp = args[0] if args else Any
        items = [_convert(v, item_tp, f"{field}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, Mapping):
            raise ConfigError(field, f"expected a mapping, got {type(value).__name__}")
        key_tp, val_tp = args if args else (Any, Any)
        return {_convert(k, key_tp, field): _convert(v, val_tp, f"{field}.{k}") for k, v in value.items()}
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(field, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(field, f"must be finite, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(field, f"expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(field, f"expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(field, f"expected a string, got {value!r}")
        return value
    raise ConfigError(field, f"unsupported annotation {_type_name(tp)}")


def build_dataclass(cls: type[T], data: Mapping[str, Any], prefix: str = "") -> T:
    """Build dataclass ``cls`` from a mapping: unknown keys, missing fields and wrong types are errors.

    After construction the dataclass's own ``__post_init__`` may raise ConfigError for range checks;
    nested field names are prefixed so the message carries the full dotted path.
    """
    hints = typing.get_type_hints(cls, globalns=vars(sys.modules[cls.__module__]))
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(map(str, data)) - set(fields))
    if unknown:
        where = f"{prefix}.{unknown[0]}" if prefix else unknown[0]
        raise ConfigError(where, f"unknown field (expected one of: {', '.join(sorted(fields))})")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        path = f"{prefix}.{name}" if prefix else name
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(path, "missing required field")
            continue
        kwargs[name] = _convert(data[name], hints[name], path)
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        if prefix and not exc.field.startswith(prefix + "."):
            raise ConfigError(f"{prefix}.{exc.field}", exc.problem) from None
        raise


def load_dataclass(cls: type[T], path: str | os.PathLike[str], section: str | None = None) -> T:
    """Load a YAML file (optionally one top-level section of it) into dataclass ``cls``."""
    data = load_yaml_mapping(path)
    if section is not None:
        if section not in data:
            raise ConfigError(section, "missing required section", path)
        data = data[section]
        if not isinstance(data, Mapping):
            raise ConfigError(section, f"expected a mapping, got {type(data).__name__}", path)
    try:
        return build_dataclass(cls, data, prefix=section or "")
    except ConfigError as exc:
        raise ConfigError(exc.field, exc.problem, path) from None


def require(condition: bool, field: str, problem: str) -> None:
    """Range-check helper for ``__post_init__``: raise ConfigError(field, problem) unless condition."""
    if not condition:
        raise ConfigError(field, problem)


def float_tuple(value: Any, n: int, field: str, *, broadcast: bool = False, bound: str = "",
                labels: str = "") -> tuple[float, ...]:
    """``n`` finite floats from ``n`` numbers (``broadcast``: or one number for all ``n``), as a tuple
    so that frozen config dataclasses built in Python stay frozen; ``bound`` ``'>= 0'`` or ``'> 0'``
    also range-checks them; ``labels`` (e.g. ``" (X, Y, Z, K, M, N)"``) goes into the length error."""
    if broadcast and isinstance(value, (int, float)) and not isinstance(value, bool):
        items: tuple[float, ...] = (float(value),) * n
    else:
        try:
            items = tuple(float(v) for v in value)
        except (TypeError, ValueError):
            expected = f"a number or {n} numbers" if broadcast else f"{n} numbers"
            raise ConfigError(field, f"expected {expected}, got {value!r}") from None
    require(len(items) == n, field, f"expected {n} numbers{labels}, got {len(items)}")
    checks = {"": lambda v: True, ">= 0": lambda v: v >= 0.0, "> 0": lambda v: v > 0.0}[bound]
    require(all(math.isfinite(v) and checks(v) for v in items), field,
            f"must be finite{' and ' + bound if bound else ''}, got {items}")
    return items


def require_mapping(data: Any, field: str) -> Mapping[str, Any]:
    """``data`` if it is a mapping (a YAML section), else ConfigError naming ``field``."""
    if not isinstance(data, Mapping):
        raise ConfigError(field, f"expected a mapping, got {type(data).__name__}")
    return data


def require_kind(data: Mapping[str, Any], field: str, kinds: Sequence[str]) -> str:
    """The section's ``kind`` entry, one of ``kinds``; ConfigError naming ``<field>.kind`` otherwise."""
    if "kind" not in data:
        raise ConfigError(f"{field}.kind", f"missing required field (one of {list(kinds)})")
    kind = data["kind"]
    if kind not in kinds:
        raise ConfigError(f"{field}.kind", f"must be one of {list(kinds)}, got {kind!r}")
    return str(kind)


def share_file(package: str, relative: str) -> Path:
    """Locate a data file a package installs under ``share/<package>/`` (colcon, pip or source tree).

    Order: the source tree next to the Python package (editable installs and checkouts), the ament
    index (colcon), then ``<sys.prefix>/share/<package>`` (plain pip install).
    """
    module = sys.modules.get(package) or __import__(package)
    candidates = [Path(module.__file__).resolve().parent.parent / relative]
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

        try:
            candidates.append(Path(get_package_share_directory(package)) / relative)
        except (PackageNotFoundError, OSError):  # OSError: AMENT_PREFIX_PATH unset (plain venv)
            pass
    except ImportError:
        pass
    candidates.append(Path(sys.prefix) / "share" / package / relative)
    for c in candidates:
        if c.exists():
            return c
    raise FileNotFoundError(f"{package}: data file '{relative}' not found in {[str(c) for c in candidates]}")
