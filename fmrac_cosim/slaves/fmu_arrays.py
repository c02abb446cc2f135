"""FMI 3 array variables as elements ``x[2]`` (1-based, ``x[1,2]`` for more dimensions)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any


@dataclass
class ArrayElement:
    """One element of an array variable, shaped like fmpy's ModelVariable where it matters."""

    name: str
    valueReference: int  # noqa: N815 - fmpy's attribute names
    type: str
    causality: str
    variability: str | None
    unit: str | None
    start: Any
    description: str | None
    element: int  # 0-based flat index
    size: int  # number of elements of the array
    dimensions: list = field(default_factory=list)
    declaredType: Any = None  # noqa: N815


def shape_of(v: Any) -> tuple[int, ...] | None:
    """The fixed shape of an array variable, or None (scalar, or a size set by a variable)."""
    dims = getattr(v, "dimensions", None) or []
    if not dims or any(d.start is None for d in dims):
        return None
    return tuple(int(d.start) for d in dims)


def array_elements(variables: list[Any]) -> list[ArrayElement]:
    """Every element of every fixed-size array variable, in row-major order."""
    out = []
    for v in variables:
        shape = shape_of(v)
        if shape is None:
            continue
        starts = str(v.start).split() if v.start is not None else []
        size = math.prod(shape)
        for k, index in enumerate(itertools.product(*(range(1, n + 1) for n in shape))):
            out.append(
                ArrayElement(
                    name=f"{v.name}[{','.join(map(str, index))}]",
                    valueReference=v.valueReference,
                    type=v.type,
                    causality=v.causality,
                    variability=v.variability,
                    unit=getattr(v, "unit", None),
                    start=_number(starts[k]) if k < len(starts) else None,
                    description=v.description,
                    element=k,
                    size=size,
                )
            )
    return out


def _number(text: str) -> float | str:
    try:
        return float(text)
    except ValueError:
        return text
