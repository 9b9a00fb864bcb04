"""The configuration as the kernels read it: one numpy record, built from the schema.

Every leaf of :class:`~baitball.config.Config` becomes one field of the record, named by
its path (``prey.r_c`` -> ``prey_r_c``, ``food.position`` -> ``food_position_0`` and
``_1``); a choice among names (``predators.c3_rule``) becomes the index of the option in
the schema's ``Literal`` (see :func:`option`), an unset optional ``-1``. The geometry (obstacles,
waypoints) is not in the record: the kernels take it as arrays (:mod:`baitball.world`).
Nothing here is kept by hand: a new key of the schema is in the record the moment it is declared, and
``tests/engine/test_params.py`` checks that every field reaches the step.
"""

from __future__ import annotations

import functools
import types
import typing
from typing import Any, Literal, get_args, get_origin

import numba
import numpy as np
from pydantic import BaseModel

from ..parameters import Config


def _strip_optional(ann):
    if get_origin(ann) in (typing.Union, types.UnionType):
        args = [a for a in get_args(ann) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return ann, False


def is_geometry(field) -> bool:
    """A field the kernels take as the world's arrays (:func:`baitball.config.geometry`)."""
    return bool((field.json_schema_extra or {}).get("geometry"))


def leaves(model: type[BaseModel] = Config, prefix: tuple = ()):
    """``(path, annotation, optional)`` of every leaf of the schema that is a column of the
    record, depth first (the geometry, :func:`is_geometry`, reaches the kernels as the
    world's arrays, :mod:`baitball.world`)."""
    for name, field in model.model_fields.items():
        if is_geometry(field):
            continue
        ann, optional = _strip_optional(field.annotation)
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            yield from leaves(ann, prefix + (name,))
        else:
            yield prefix + (name,), ann, optional


def _columns(path, ann):
    """Record columns ``(name, dtype)`` of one leaf."""
    name = "_".join(path)
    if get_origin(ann) is Literal or ann in (int, bool):
        return [(name, np.int64)]
    if ann is float:
        return [(name, np.float64)]
    if get_origin(ann) is tuple and all(a is float for a in get_args(ann)):
        return [(f"{name}_{i}", np.float64) for i in range(len(get_args(ann)))]
    raise TypeError(f"config leaf {'.'.join(path)}: no record type for {ann!r}")


_LEAVES = list(leaves())
DTYPE = np.dtype([c for path, ann, _ in _LEAVES for c in _columns(path, ann)], align=True)


def option(key: str, value: str) -> int:
    """The record's code of ``value`` for the choice ``key`` (``"sim.mode"``)."""
    for path, ann, _ in _LEAVES:
        if ".".join(path) == key:
            return get_args(ann).index(value)
    raise KeyError(key)


def _value(ann, optional, v) -> list[Any]:
    if v is None:
        return [-1]
    if get_origin(ann) is Literal:
        return [get_args(ann).index(v)]
    if get_origin(ann) is tuple:
        return list(v)
    return [v]


@functools.lru_cache(maxsize=256)
def _row(cfg: Config) -> tuple:
    # a Config is frozen: its record is made once (60 us), not at every init
    row = []
    for path, ann, optional in _LEAVES:
        v = cfg
        for part in path:
            v = getattr(v, part)
        row.extend(_value(ann, optional, v))
    return tuple(row)


def table(cfg: Config) -> np.ndarray:
    """``cfg`` as an array of one record of :data:`DTYPE`, as the kernels take it.

    A plain structured array, not a ``recarray``: numba gives both the same type, but its
    dispatcher types a ``recarray`` argument in some 2 us a call and a plain array in
    0.3 us, a tenth of a point-mass paper step."""
    t = np.array([_row(cfg)], dtype=DTYPE)
    # plain Python (NUMBA_DISABLE_JIT=1) reads the record's fields as attributes
    return t.view(np.recarray) if numba.config.DISABLE_JIT else t


def record(cfg: Config) -> np.record:
    """``cfg`` as one record of :data:`DTYPE` (attribute access, in and out of numba)."""
    return table(cfg).view(np.recarray)[0]
