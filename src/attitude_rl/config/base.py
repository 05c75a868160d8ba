"""The one pydantic base of every config section: unknown keys refused, immutable, no NaN or infinity, and no
value silently converted to another kind (pydantic's lax mode reads ``wheel: true`` as wheel 1, ``start_s: '3000'``
as 3000.0 and ``gravity_gradient: 1`` as true)."""

from __future__ import annotations

import enum
import numbers
import typing
from functools import cache
from pathlib import PurePath
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationInfo, field_validator

_BOOL, _NUMBER, _TEXT, _OTHER = "a boolean", "a number", "text", "other"
MAX_MAGNITUDE = 1e15  # of a real-valued setting: products of a few stay far inside float64 (1e308)


def _kinds(annotation: Any) -> frozenset[str]:
    try:
        return _kinds_of_hashable(annotation)
    except TypeError:  # an annotation with unhashable metadata: the same answer, not cached
        return _kinds_of_hashable.__wrapped__(annotation)


@cache
def _kinds_of_hashable(annotation: Any) -> frozenset[str]:
    """The kinds of plain value (:data:`_BOOL`, :data:`_NUMBER`, :data:`_TEXT`) that ``annotation`` accepts
    anywhere inside it (through ``Annotated``, unions, lists, tuples and dict values); :data:`_OTHER` where it
    cannot tell (``Any``, a nested model, which checks its own fields)."""
    if annotation is Any or annotation is object:
        return frozenset({_OTHER})
    if annotation is bool:
        return frozenset({_BOOL})
    if annotation in (int, float):
        return frozenset({_NUMBER})
    if isinstance(annotation, type):
        if issubclass(annotation, bool):
            return frozenset({_BOOL})
        if issubclass(annotation, (str, PurePath, enum.Enum)):
            return frozenset({_TEXT})
        if issubclass(annotation, numbers.Number):
            return frozenset({_NUMBER})
        return frozenset({_OTHER})
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Literal:
        return frozenset(_kind_of(v) for v in args)
    if origin is typing.Annotated:
        return _kinds(args[0])
    if origin is dict:
        return _kinds(args[1]) if len(args) == 2 else frozenset({_OTHER})
    if not args:
        return frozenset({_OTHER})
    return frozenset().union(*(_kinds(a) for a in args if a is not type(None)))


@cache
def _whole_only(annotation: Any) -> bool:
    """Whether the numbers ``annotation`` accepts are whole numbers only (``int``, not ``float``) anywhere inside
    it: pydantic's lax mode reads 1.0 as 1 for those, and 1.5 as an error of its own wording."""
    numeric = set()

    def walk(a):
        if a in (int, float) or (isinstance(a, type) and issubclass(a, numbers.Number) and not issubclass(a, bool)):
            numeric.add(int if (a is int or (isinstance(a, type) and issubclass(a, numbers.Integral))) else float)
            return
        for arg in typing.get_args(a):
            if typing.get_origin(a) is typing.Annotated and arg is not typing.get_args(a)[0]:
                continue
            walk(arg)

    try:
        walk(annotation)
    except TypeError:
        return False
    return numeric == {int}


def _literals(annotation: Any) -> list:
    """The values of every ``Literal`` inside ``annotation`` (for the message: the allowed values)."""
    if typing.get_origin(annotation) is typing.Literal:
        return list(typing.get_args(annotation))
    return [v for a in typing.get_args(annotation) for v in _literals(a)]


def _kind_of(value: Any) -> str:
    if isinstance(value, bool) or type(value).__name__ == "bool_":  # numpy's bool is no int subclass
        return _BOOL
    if isinstance(value, numbers.Number):
        return _NUMBER
    if isinstance(value, str):
        return _TEXT
    return _OTHER


def _leaves(value: Any, depth: int = 0):
    """The plain values inside lists, tuples and dict values of ``value`` (a YAML tree, bounded in depth by the
    loader)."""
    if isinstance(value, (list, tuple)) and depth < 8:
        for v in value:
            yield from _leaves(v, depth + 1)
    elif isinstance(value, dict) and depth < 8:
        for v in value.values():
            yield from _leaves(v, depth + 1)
    else:
        yield value


class StrictModel(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_silent_conversion(cls, value: Any, info: ValidationInfo) -> Any:
        """Refuse a boolean where a number is expected (and a number where a boolean is), and text where only a
        number or boolean is: pydantic would convert each without a word. A model-valued field (a dict) is left
        to that model, which checks its own fields."""
        field = cls.model_fields.get(info.field_name) if info.field_name else None
        if field is None or value is None:
            return value
        accepted = _kinds(field.annotation)
        if _OTHER in accepted:
            return value
        for leaf in _leaves(value):
            kind = _kind_of(leaf)
            if kind != _OTHER and kind not in accepted:
                want = " or ".join(sorted(accepted))
                hint = " (write it without quotes)" if kind == _TEXT and _NUMBER in accepted else ""
                if allowed := _literals(field.annotation):
                    hint += "; allowed values: " + ", ".join(map(repr, allowed))
                shown = str(leaf).lower() if kind == _BOOL else repr(leaf)  # as YAML writes it
                raise ValueError(f"{want} expected, got {kind} ({shown}){hint}"[:300])
            if kind == _NUMBER and isinstance(leaf, float) and abs(leaf) > MAX_MAGNITUDE:
                raise ValueError(f"a number of magnitude at most {MAX_MAGNITUDE:g} expected, got {leaf!r} (the "
                                 "simulation's arithmetic would overflow)")
            if kind == _NUMBER and isinstance(leaf, float) and _whole_only(field.annotation):
                raise ValueError(f"a whole number expected (written without a decimal point), got {leaf!r}"[:300])
        return value
