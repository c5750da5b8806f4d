r"""Polygon input for the planner: parsing, validation, convex hull and the object frame.

The planner works on a :class:`PlanarObject`: the convex hull of the given polygon (the paper, §5.2:
"if the polygon is not convex, we can reason on its convex hull"), listed counter-clockwise without
repeated or collinear vertices, together with the object frame:

* the **reference point** of torques is the centroid of the polygon as given (the centre of mass of
  a uniform lamina, holes included), not of its hull;
* the **torque weight** defaults to :math:`\lambda = 1/\rho^2`, :math:`\rho` the largest distance
  from the centroid to a hull vertex (:func:`graspopt.torque_weight`), so a unit force at the
  object's rim has a torque of wrench-space size 1 and Q does not depend on the unit of length.

Accepted inputs (see :func:`as_planar_object`): a shapely ``Polygon``; a sequence of ``(x, y)``
pairs; a WKT string; a GeoJSON string or mapping (a ``Polygon`` geometry, or a ``Feature`` /
one-feature ``FeatureCollection`` holding one); a path to a ``.wkt``, ``.json`` or ``.geojson``
file holding any of these (a ``.json`` file may also hold a bare list of coordinates).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.arrays import FloatArray
from ..core.grasp import characteristic_length, torque_weight
from ..errors import InvalidGeometryError, InvalidGraspError

COLLINEAR_RTOL = 1e-9
"""A hull vertex whose turn (cross product of its two edges) is below this fraction of the squared
object size is collinear with its neighbours and dropped."""

AREA_RTOL = 1e-12
"""A polygon whose area is below this fraction of its bounding box's squared diagonal is flat."""

CONVEX_RTOL = 1e-9
"""A polygon whose hull is larger by more than this fraction of its area is non-convex."""

_WKT_WORDS = ("POLYGON", "MULTIPOLYGON", "POINT", "LINESTRING", "GEOMETRYCOLLECTION", "MULTIPOINT")


@dataclass(frozen=True, eq=False)
class PlanarObject:
    r"""A convex polygonal object in its own frame, ready for planning.

    Attributes
    ----------
    vertices : ndarray, shape (n, 2)
        Hull vertices, counter-clockwise, no repeats, no collinear vertices. Edge ``e`` runs from
        ``vertices[e]`` to ``vertices[(e + 1) % n]``.
    centroid : ndarray, shape (2,)
        Reference point of torques: the centroid of the polygon as given.
    lam : float
        Torque weight :math:`\lambda` (default :math:`1/\rho^2`).
    rho : float
        Largest centroid-to-vertex distance :math:`\rho`.
    source : shapely Polygon
        The polygon as given (before the hull), for drawing.
    notes : tuple of str
        What was done to the input (convex hull taken, holes ignored, vertices dropped).

    Examples
    --------
    >>> obj = as_planar_object([(0, 0), (2, 0), (2, 1), (0, 1)])
    >>> obj.n, obj.centroid.tolist(), round(obj.lam, 3)
    (4, [1.0, 0.5], 0.8)
    """

    vertices: FloatArray
    centroid: FloatArray
    lam: float
    rho: float
    source: Any
    notes: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        """Number of hull vertices (and edges)."""
        return int(self.vertices.shape[0])

    @property
    def edge_vectors(self) -> FloatArray:
        """``vertices[e + 1] - vertices[e]``, shape (n, 2)."""
        return np.roll(self.vertices, -1, axis=0) - self.vertices

    @property
    def edge_normal_angles(self) -> FloatArray:
        """Angle in [0, 2π) of each edge's outward normal (edge turned -90°), cyclically rising."""
        d = self.edge_vectors
        return np.mod(np.arctan2(-d[:, 0], d[:, 1]), 2.0 * np.pi)

    def __repr__(self) -> str:
        c = ", ".join(f"{v:.6g}" for v in self.centroid)
        return f"PlanarObject({self.n} vertices, centroid=({c}), lam={self.lam:.6g})"

    def support(self, direction: FloatArray) -> float:
        r"""The support value :math:`h(a) = \max_v a^\top v`."""
        return float(np.max(self.vertices @ direction))


def _load_text(text: str) -> Any:
    """A shapely geometry or a coordinate list from WKT or JSON text."""
    import shapely
    import shapely.geometry

    stripped = text.strip()
    if not stripped:
        raise InvalidGeometryError("the polygon text is empty")
    if stripped.split("(", 1)[0].strip().upper().split(" ")[0] in _WKT_WORDS:
        try:
            return shapely.from_wkt(stripped)
        except Exception as exc:  # shapely raises GEOSException subclasses
            raise InvalidGeometryError(f"could not parse the WKT polygon: {exc}") from exc
    try:
        data = json.loads(stripped)
    except json.JSONDecodeError as exc:
        raise InvalidGeometryError(
            f"could not read the polygon: not WKT and not JSON ({exc.msg} at line {exc.lineno})"
        ) from exc
    return data


def _from_mapping(data: Mapping[str, Any]) -> Any:
    """The geometry of a GeoJSON mapping (a geometry, a Feature or a one-feature collection)."""
    import shapely.geometry

    kind = data.get("type")
    if kind == "FeatureCollection":
        features = data.get("features") or []
        if len(features) != 1:
            raise InvalidGeometryError(
                "a GeoJSON FeatureCollection must hold exactly one polygon feature, "
                f"got {len(features)}"
            )
        return _from_mapping(features[0])
    if kind == "Feature":
        geometry = data.get("geometry")
        if not isinstance(geometry, Mapping):
            raise InvalidGeometryError("the GeoJSON Feature has no geometry")
        return _from_mapping(geometry)
    try:
        return shapely.geometry.shape(data)
    except Exception as exc:
        raise InvalidGeometryError(
            f"could not read the GeoJSON geometry ({type(exc).__name__}: {exc})"
        ) from exc


def _from_coordinates(value: ArrayLike) -> Any:
    import shapely.geometry

    try:
        coords = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidGeometryError(
            f"polygon coordinates must be numeric (x, y) pairs: {exc}"
        ) from exc
    if coords.ndim != 2 or coords.shape[1] != 2:
        raise InvalidGeometryError(
            f"polygon coordinates must have shape (n, 2), got {coords.shape}"
        )
    _check_finite(coords)
    if coords.shape[0] < 3:
        raise InvalidGeometryError(f"a polygon needs at least 3 vertices, got {coords.shape[0]}")
    return shapely.geometry.Polygon(coords)


def _check_finite(coords: FloatArray) -> None:
    bad = np.flatnonzero(~np.all(np.isfinite(coords), axis=1))
    if bad.size:
        raise InvalidGeometryError(
            f"polygon vertex {bad[0]} is not finite (NaN or inf): {coords[bad[0]].tolist()}"
        )


def _to_geometry(shape: Any) -> Any:
    """Whatever the user gave, as a shapely geometry."""
    import shapely.geometry.base

    if isinstance(shape, shapely.geometry.base.BaseGeometry):
        return shape
    if isinstance(shape, Path):
        return _to_geometry(_read_file(shape))
    if isinstance(shape, str):
        stripped = shape.strip()
        if not stripped:
            raise InvalidGeometryError("the polygon is an empty string")
        looks_inline = (
            stripped.startswith(("{", "["))
            or stripped.split("(", 1)[0].strip().upper().split(" ")[0] in _WKT_WORDS
        )
        if not looks_inline:
            return _to_geometry(_read_file(Path(shape)))
        return _to_geometry(_load_text(shape))
    if isinstance(shape, Mapping):
        return _from_mapping(shape)
    if isinstance(shape, (Sequence, np.ndarray)):
        return _from_coordinates(shape)
    raise InvalidGeometryError(
        f"cannot read a polygon from a {type(shape).__name__}: give a shapely Polygon, a list of "
        "(x, y) pairs, WKT, GeoJSON, or a path to a .wkt/.json/.geojson file"
    )


def _read_file(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidGeometryError(
            f"{str(path)!r} is neither WKT, GeoJSON nor an existing file"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidGeometryError(f"could not read the polygon file {str(path)!r}: {exc}") from exc
    try:
        return _load_text(text)
    except InvalidGeometryError as exc:
        raise InvalidGeometryError(f"{path}: {exc}") from exc


def _validated_polygon(geometry: Any) -> Any:
    """Check that ``geometry`` is one simple polygon of positive area; return it."""
    import shapely
    import shapely.validation

    kind = geometry.geom_type
    if kind == "MultiPolygon":
        raise InvalidGeometryError(
            f"got a MultiPolygon of {len(geometry.geoms)} parts; the planner grasps one polygon"
        )
    if kind != "Polygon":
        raise InvalidGeometryError(f"expected a Polygon, got a {kind}")
    if geometry.is_empty:
        raise InvalidGeometryError("the polygon is empty")
    if geometry.has_z:
        geometry = shapely.force_2d(geometry)
    coords = np.asarray(geometry.exterior.coords, dtype=float)
    _check_finite(coords)
    distinct = np.unique(coords, axis=0)
    if distinct.shape[0] < 3:
        raise InvalidGeometryError(
            f"a polygon needs at least 3 distinct vertices, got {distinct.shape[0]}"
        )
    size = float(np.linalg.norm(np.ptp(coords, axis=0)))
    if geometry.exterior.convex_hull.area <= AREA_RTOL * size**2:
        raise InvalidGeometryError("the polygon has zero area (its vertices are collinear)")
    if not geometry.is_valid:
        reason = shapely.validation.explain_validity(geometry)
        raise InvalidGeometryError(f"the polygon is not valid (self-intersecting?): {reason}")
    if geometry.area <= AREA_RTOL * size**2:
        raise InvalidGeometryError("the polygon has zero area")
    return geometry


def hull_vertices(points: FloatArray) -> FloatArray:
    """Counter-clockwise convex hull of ``points`` without collinear vertices (monotone chain)."""
    pts = np.unique(points, axis=0)  # sorted by x, then y
    scale = float(np.max(np.ptp(pts, axis=0))) ** 2
    tol = COLLINEAR_RTOL * scale

    def chain(seq: FloatArray) -> list[FloatArray]:
        out: list[FloatArray] = []
        for p in seq:
            while len(out) >= 2:
                a, b = out[-2], out[-1]
                cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
                if cross > tol:
                    break
                out.pop()
            out.append(p)
        return out

    lower = chain(pts)
    upper = chain(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def as_planar_object(shape: Any, lam: float | None = None) -> PlanarObject:
    r"""Read and validate a polygon and set up its object frame.

    Parameters
    ----------
    shape : shapely Polygon, sequence of (x, y), str, Path or mapping
        The polygon (see the module docstring for the accepted forms).
    lam : float, optional
        Torque weight :math:`\lambda`; default :math:`1/\rho^2`.

    Raises
    ------
    InvalidGeometryError
        Fewer than 3 distinct vertices, zero area, self-intersection, NaN/inf, unreadable text.

    Examples
    --------
    >>> obj = as_planar_object("POLYGON ((0 0, 2 0, 1 0.2, 2 1, 0 1, 0 0))")
    >>> obj.n, obj.notes[0].split(":")[0]
    (4, 'the polygon is not convex')
    """
    polygon = _validated_polygon(_to_geometry(shape))
    notes: list[str] = []
    exterior = np.asarray(polygon.exterior.coords, dtype=float)[:-1]
    vertices = hull_vertices(exterior)
    hull_area = float(polygon.convex_hull.area)
    if len(polygon.interiors):
        notes.append(
            f"{len(polygon.interiors)} hole(s) ignored for contact (they still move the centroid)"
        )
    shell_area = float(abs(_signed_area(exterior)))
    if hull_area > shell_area * (1.0 + CONVEX_RTOL):
        notes.append(
            f"the polygon is not convex: planned on its convex hull ({vertices.shape[0]} of "
            f"{exterior.shape[0]} vertices; the paper, §5.2)"
        )
    elif vertices.shape[0] < np.unique(exterior, axis=0).shape[0]:
        dropped = np.unique(exterior, axis=0).shape[0] - vertices.shape[0]
        notes.append(f"{dropped} collinear vertex(es) dropped")
    centroid = np.array(polygon.centroid.coords[0], dtype=float)
    rho = characteristic_length(vertices, centroid)
    if lam is None:
        lam_value = torque_weight(rho)
    else:
        lam_value = float(lam)
        if not np.isfinite(lam_value) or lam_value < 0:
            raise InvalidGraspError(f"lam must be finite and >= 0, got {lam}")
    for arr in (vertices, centroid):
        arr.setflags(write=False)
    return PlanarObject(vertices, centroid, lam_value, rho, polygon, tuple(notes))


def _signed_area(points: FloatArray) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


__all__ = ["PlanarObject", "as_planar_object", "hull_vertices"]
