"""Hypothesis strategies for hostile input: extreme numbers, wrong types, wrong shapes, text, None,
booleans, deep nesting, and grasps and polygons drawn as arrays (so a failure shrinks to a small
grasp or polygon, not to an integer seed)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

EXTREMES = [
    math.nan,
    math.inf,
    -math.inf,
    0.0,
    -0.0,
    -1.0,
    1e-300,
    5e-324,
    1e-160,
    1e154,
    1e160,
    1e300,
    -1e300,
    1.7976931348623157e308,
]
"""Numbers that break naive arithmetic: NaN, infinities, underflow, overflow of squares."""

extreme_floats = st.one_of(
    st.sampled_from(EXTREMES),
    st.floats(allow_nan=True, allow_infinity=True),
)

finite_floats = st.one_of(
    st.sampled_from([0.0, -1.0, 1e-300, 1e-160, 1e154, 1e300, -1e300, 1e-12, 1e12]),
    st.floats(min_value=-1e6, max_value=1e6, allow_nan=False),
)

scalar_junk = st.one_of(
    extreme_floats,
    st.integers(min_value=-(2**70), max_value=2**70),
    st.just(10**400),
    st.booleans(),
    st.none(),
    st.sampled_from(["abc", "", "nan", "1.5", "auto", "l1", "exact", "\x00", "é" * 3]),
    st.text(max_size=4),
    st.binary(max_size=4),
    st.complex_numbers(max_magnitude=10, allow_nan=False),
)
"""One hostile scalar: any number, text, bytes, None, a bool, a complex number."""


def nested(depth: int, leaf: Any = 1.0) -> Any:
    """A list nested ``depth`` deep (built without recursion)."""
    value = leaf
    for _ in range(depth):
        value = [value]
    return value


hostile_arrays = st.one_of(
    hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
        elements=extreme_floats,
    ),
    hnp.arrays(
        st.sampled_from([np.int64, np.bool_, np.complex128, np.dtype("U3"), np.dtype("S2")]),
        hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=3),
    ),
)

hostile_values = st.one_of(
    scalar_junk,
    hostile_arrays,
    st.recursive(
        scalar_junk,
        lambda children: st.one_of(
            st.lists(children, max_size=4),
            st.dictionaries(st.text(max_size=3), children, max_size=3),
        ),
        max_leaves=8,
    ),
    st.integers(min_value=30, max_value=3000).map(nested),
    st.builds(object),
)
"""Anything a careless or malicious caller may pass where a value is expected."""


@st.composite
def grasp_arguments(draw: st.DrawFn, *, hostile: bool = True) -> dict[str, Any]:
    """Arguments of :class:`graspopt.Grasp`, drawn as arrays: mostly well-formed, with extreme
    values (and, if ``hostile``, sometimes a wrong type or shape) in some of them."""
    dim = draw(st.sampled_from([2, 3]))
    n = draw(st.integers(min_value=1, max_value=5))
    numbers = extreme_floats if hostile else finite_floats
    coordinates = st.one_of(finite_floats, numbers) if hostile else finite_floats
    args: dict[str, Any] = {
        "points": draw(hnp.arrays(np.float64, (n, dim), elements=coordinates)),
        "normals": draw(hnp.arrays(np.float64, (n, dim), elements=coordinates)),
        "mu": draw(
            st.one_of(
                st.floats(min_value=0.0, max_value=2.0),
                hnp.arrays(np.float64, (n,), elements=st.floats(min_value=0.0, max_value=2.0)),
                numbers,
            )
        ),
    }
    contact = draw(st.sampled_from(["hard", "hard", "frictionless", "soft"]))
    if contact == "soft" and dim == 3:
        args["contact"] = "soft"
        args["torsion"] = draw(st.one_of(st.floats(min_value=0.0, max_value=1.0), numbers))
    elif contact == "frictionless":
        args["contact"] = contact
    if dim == 3:
        args["cone"] = draw(st.sampled_from(["pyramid", "exact"]))
        args["edges"] = draw(st.integers(min_value=3, max_value=12))
    if draw(st.booleans()):
        args["lam"] = draw(st.one_of(st.just("auto"), st.floats(min_value=0.0, max_value=4.0)))
    if draw(st.booleans()):
        args["center"] = draw(hnp.arrays(np.float64, (dim,), elements=coordinates))
    if hostile and draw(st.integers(min_value=0, max_value=3)) == 0:
        field = draw(st.sampled_from(sorted(args)))
        args[field] = draw(hostile_values)
    return args


@st.composite
def polygons(draw: st.DrawFn) -> np.ndarray:
    """A polygon's vertices (n, 2), n in [3, 8], with few binary digits (so a shifted copy is the
    same shape exactly); convex or not, valid or not."""
    n = draw(st.integers(min_value=3, max_value=8))
    grid = st.integers(min_value=-16, max_value=16).map(lambda k: k / 4)
    return draw(hnp.arrays(np.float64, (n, 2), elements=grid))


@st.composite
def convex_polygons(draw: st.DrawFn) -> np.ndarray:
    """A convex polygon with few binary digits: points on a circle of radius up to 2**14, at
    multiples of 16, so it is the same shape exactly after a shift by up to 1e17 (whose float
    spacing is 16)."""
    n = draw(st.integers(min_value=3, max_value=9))
    angles = np.sort(
        draw(
            hnp.arrays(
                np.float64, (n,), elements=st.floats(0, 2 * math.pi, exclude_max=True), unique=True
            )
        )
    )
    radius = draw(st.integers(min_value=4, max_value=64))
    return np.round(radius * np.c_[np.cos(angles), np.sin(angles)] * 16) * 16


__all__ = [
    "EXTREMES",
    "convex_polygons",
    "extreme_floats",
    "finite_floats",
    "grasp_arguments",
    "hostile_arrays",
    "hostile_values",
    "nested",
    "polygons",
    "scalar_junk",
]
