"""Settings defined once: dataclass fields that carry their help text and bounds.

A settings dataclass (TrainConfig, SACConfig, EvalSettings) declares each field with `option`,
giving its default, help text and, where they apply, allowed values, bounds and unit. From that
one declaration come:
* validation (`validate`, called from the dataclass's `__post_init__`): type, finiteness,
  bounds and allowed values, with a message that names the field and what it may be;
* command-line flags (`add_arguments`, `from_arguments`): `--field-name` for every field,
  `--field-name / --no-field-name` for a boolean;
* the pipeline config's JSON schema (`schema_properties`: names, types, defaults, bounds,
  allowed values, help), which mlpcpg.pipeline_schema writes into
  workflows/schemas/config.schema.yaml.
"""

from __future__ import annotations

import argparse
import math
import types
import typing
from dataclasses import MISSING, Field, field, fields
from typing import Any


def option(default: Any, help: str, *, choices: tuple | None = None, ge: float | None = None,
           gt: float | None = None, le: float | None = None, lt: float | None = None,
           unit: str = "", flag: str | None = None, **field_kwargs: Any) -> Any:
    """A dataclass field with its help text, allowed values (`choices`), bounds (`ge` >=,
    `gt` >, `le` <=, `lt` <) and `unit` (shown in messages, e.g. "rad/s"). `flag` names an
    extra, shorter command-line spelling of the option (e.g. "--config")."""
    metadata = {"help": help, "choices": choices, "ge": ge, "gt": gt, "le": le, "lt": lt,
                "unit": unit, "flag": flag}
    if isinstance(default, list | dict):
        return field(default_factory=lambda: type(default)(default), metadata=metadata,
                     **field_kwargs)
    return field(default=default, metadata=metadata, **field_kwargs)


def field_types(cls: type) -> dict[str, Any]:
    """Each field's resolved type (annotations are strings under postponed evaluation)."""
    return typing.get_type_hints(cls)


def _base_type(annotation: Any) -> tuple[type, bool]:
    """(the type, whether None is allowed) of an annotation such as `float | None`."""
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        return args[0], True
    return annotation, False


def _bounds_text(meta: dict) -> str:
    low = (f"{meta['ge']:g}", "[") if meta["ge"] is not None else \
        (f"{meta['gt']:g}", "(") if meta["gt"] is not None else None
    high = (f"{meta['le']:g}", "]") if meta["le"] is not None else \
        (f"{meta['lt']:g}", ")") if meta["lt"] is not None else None
    if low and high:
        return f" in {low[1]}{low[0]}, {high[0]}{high[1]}"
    if low:
        return f" {'>=' if low[1] == '[' else '>'} {low[0]}"
    if high:
        return f" {'<=' if high[1] == ']' else '<'} {high[0]}"
    return ""


def _in_bounds(value: float, meta: dict) -> bool:
    return ((meta["ge"] is None or value >= meta["ge"])
            and (meta["gt"] is None or value > meta["gt"])
            and (meta["le"] is None or value <= meta["le"])
            and (meta["lt"] is None or value < meta["lt"]))


def requirement(f: Field, annotation: Any) -> str:
    """What a field's value must be, in words ("an integer >= 1", "one of a, b", ...)."""
    meta = f.metadata
    kind, nullable = _base_type(annotation)
    unit = f" [{meta['unit']}]" if meta.get("unit") else ""
    if meta.get("choices"):
        text = f"one of {', '.join(map(str, meta['choices']))}"
    elif kind is bool:
        text = "true or false"
    elif kind is int:
        text = f"an integer{_bounds_text(meta)}"
    elif kind is float:
        text = f"a finite number{_bounds_text(meta)}{unit}"
    else:
        text = f"a {kind.__name__}"
    return text + (" or null" if nullable else "")


def check_value(f: Field, annotation: Any, value: Any) -> bool:
    """Whether `value` is allowed for field `f`."""
    meta = f.metadata
    kind, nullable = _base_type(annotation)
    if value is None:
        return nullable
    if meta.get("choices"):
        return value in meta["choices"]
    if kind is bool:
        return isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool) and _in_bounds(value, meta)
    if kind is float:
        return (isinstance(value, int | float) and not isinstance(value, bool)
                and math.isfinite(value) and _in_bounds(value, meta))
    return isinstance(value, kind)


def validate(settings: Any, prefix: str) -> None:
    """Check every `option` field of a dataclass instance; ValueError names the first bad one
    (`prefix.field must be ..., got ...`)."""
    hints = field_types(type(settings))
    for f in fields(settings):
        if "help" not in f.metadata:
            continue
        value = getattr(settings, f.name)
        if not check_value(f, hints[f.name], value):
            raise ValueError(f"{prefix}.{f.name} must be {requirement(f, hints[f.name])}, "
                             f"got {value!r}")


def flag_name(name: str) -> str:
    return "--" + name.replace("_", "-")


def add_arguments(parser: argparse.ArgumentParser, cls: type, required: tuple[str, ...] = (),
                  skip: tuple[str, ...] = (), prefix: str = "") -> None:
    """One flag per `option` field of `cls` (not in `skip`), with its default and help, named
    `--<prefix><field-name>` (a prefix keeps the fields of two classes apart: "ppo_"); the
    parsed values are checked by the dataclass itself, so a bad value fails with its name."""
    hints = field_types(cls)
    for f in fields(cls):
        if "help" not in f.metadata or f.name in skip:
            continue
        kind, nullable = _base_type(hints[f.name])
        meta = f.metadata
        names = [flag_name(prefix + f.name)] + ([meta["flag"]] if meta.get("flag") else [])
        default = None if f.name in required else \
            (f.default if f.default is not MISSING else f.default_factory())
        kwargs: dict[str, Any] = {"dest": prefix + f.name, "default": default}
        if kind is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
        else:
            kwargs["type"] = kind
            if meta.get("choices"):
                kwargs["choices"] = list(meta["choices"])
        if f.name in required:
            kwargs["required"] = True
        unit = f" [{meta['unit']}]" if meta.get("unit") else ""
        shown = "required" if f.name in required else f"default: {default}"
        kwargs["help"] = f"{meta['help']}{unit} ({shown})"
        if nullable and kind is not bool:
            kwargs["help"] += "; omit for none"
        parser.add_argument(*names, **kwargs)


def from_arguments(args: argparse.Namespace, cls: type, prefix: str = "") -> dict[str, Any]:
    """The values of `cls`'s fields that `args` holds (as parsed by `add_arguments` with the
    same `prefix`)."""
    return {f.name: getattr(args, prefix + f.name) for f in fields(cls)
            if hasattr(args, prefix + f.name)}


_JSON_TYPES = {bool: "boolean", int: "integer", float: "number", str: "string"}
_JSON_BOUNDS = {"ge": "minimum", "gt": "exclusiveMinimum", "le": "maximum",
                "lt": "exclusiveMaximum"}


def schema_properties(cls: type, skip: tuple[str, ...] = (), prefix: str = "") -> dict[str, dict]:
    """JSON-schema properties of `cls`'s `option` fields (type, default, allowed values,
    bounds, description naming the `--<prefix><field-name>` option): what the pipeline config
    schema must say about them."""
    hints = field_types(cls)
    properties = {}
    for f in fields(cls):
        if "help" not in f.metadata or f.name in skip:
            continue
        kind, nullable = _base_type(hints[f.name])
        meta = f.metadata
        prop: dict[str, Any] = {"type": [_JSON_TYPES[kind], "null"] if nullable
                                else _JSON_TYPES[kind]}
        if meta.get("choices"):
            prop["enum"] = list(meta["choices"])
        prop.update({_JSON_BOUNDS[k]: meta[k] for k in _JSON_BOUNDS if meta.get(k) is not None})
        prop["default"] = f.default
        unit = f"[{meta['unit']}] " if meta.get("unit") else ""
        prop["description"] = f"{unit}{meta['help']} (`{flag_name(prefix + f.name)}`)"
        properties[f.name] = prop
    return properties
