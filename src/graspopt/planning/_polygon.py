r"""Polygon input for the planner: parsing, validation, convex hull and the object frame.

The planner works on a :class:`PlanarObject`: the convex hull of the given polygon (the paper, §5.2:
"if the polygon is not convex, we can reason on its convex hull"), listed counter-clockwise without
repeated or collinear vertices, together with the object frame:

* the **reference point** of torques is the centroid of the polygon as given (the centre of mass of
  a uniform lamina, holes included), not of its hull;
* the **torque weight** defaults to :math:`\lambda = 1/\rho^2`, :math:`\rho` the largest distance
  from the centroid to a hull vertex (:func:`graspopt.torque_weight`), so a unit force at the
  object's rim has a torque of wrench-space size 1 and Q does not depend on the unit of length.

* the **local frame**: the planner works on the polygon translated to the centre of its bounding
  box and scaled by a power of two to unit size (:class:`Frame`), so that a polygon far from the
  origin (at 1e17) or very small or large plans exactly like the same shape at the origin;
  results are mapped back to the user's frame (the scaling is exact, the translation rounds once).

Accepted inputs (see :func:`as_planar_object`): a shapely ``Polygon``; a sequence of ``(x, y)``
pairs; a WKT string; a GeoJSON string or mapping (a ``Polygon`` geometry, or a ``Feature`` /
one-feature ``FeatureCollection`` holding one); a path to a ``.wkt``, ``.json`` or ``.geojson``
file holding any of these (a ``.json`` file may also hold a bare list of coordinates). Files are
read as :mod:`graspopt.io` reads tables: UTF-8 (with or without a byte-order mark) or UTF-16 with
one, at most :data:`~graspopt.io._paths.MAX_TABLE_BYTES`, JSON nested at most
:data:`~graspopt.io._text.MAX_JSON_DEPTH` deep; anything else is an
:class:`~graspopt.InvalidGeometryError`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core._arrays import FloatArray, IntArray, bounded_repr, numeric_array, real_number
from ..core._grasp import TORQUE_WEIGHT_RANGE, characteristic_length, torque_weight
from ..errors import InvalidGeometryError, InvalidGraspError
from ..io._paths import MAX_TABLE_BYTES
from ..io._text import decode_text, parse_json

COLLINEAR_RTOL = 1e-9
"""A hull vertex whose turn (cross product of its two edges) is below this fraction of the squared
object size is collinear with its neighbours and dropped."""

AREA_RTOL = 1e-12
"""A polygon whose area is below this fraction of its bounding box's squared diagonal is flat."""

CONVEX_RTOL = 1e-9
"""A polygon whose hull is larger by more than this fraction of its area is non-convex."""

_WKT_WORDS = ("POLYGON", "MULTIPOLYGON", "POINT", "LINESTRING", "GEOMETRYCOLLECTION", "MULTIPOINT")


@dataclass(frozen=True)
class Frame:
    r"""The similarity :math:`x_\text{local} = (x - o) / s` from the user's frame to a local one.

    ``origin`` :math:`o` is the centre of the polygon's bounding box and ``scale`` :math:`s` the
    largest power of two at or below its largest coordinate distance from :math:`o`, so local
    coordinates lie in (-2, 2) and scaling is exact. Lengths scale by :math:`s`, torque weights by :math:`s^2`.

    Examples
    --------
    >>> f = Frame.of(np.array([[1e17, 1e17], [1e17 + 32, 1e17 + 32]]))
    >>> f.origin == (1e17 + 16, 1e17 + 16), f.scale, f.to_local(np.array([[1e17, 1e17]])).tolist()
    (True, 16.0, [[-1.0, -1.0]])
    """

    origin: tuple[float, float] = (0.0, 0.0)
    scale: float = 1.0

    @classmethod
    def of(cls, points: FloatArray) -> Frame:
        """The frame that centres ``points`` (n, 2) and scales them to about unit size."""
        low, high = np.min(points, axis=0), np.max(points, axis=0)
        origin = low / 2 + high / 2  # (no overflow near the float limit)
        reach = float(np.max(np.abs(points - origin)))  # (at most half the span: finite)
        # the power of two with reach / scale in [1, 2)
        scale = math.ldexp(1.0, math.frexp(reach)[1] - 1) if reach > 0 else 1.0
        return cls((float(origin[0]), float(origin[1])), scale)

    def to_local(self, points: FloatArray) -> FloatArray:
        """User coordinates (n, 2) to local ones."""
        return (np.asarray(points, dtype=float) - np.asarray(self.origin)) / self.scale

    def to_user(self, points: FloatArray) -> FloatArray:
        """Local coordinates (n, 2) to the user's."""
        return np.asarray(self.origin) + self.scale * np.asarray(points, dtype=float)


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
    frame : Frame
        The frame these coordinates are in: the identity for the object as the user gave it,
        the local frame for the object the planner works on (:meth:`local`).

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
    frame: Frame = Frame()
    local_object: PlanarObject | None = None

    def local(self) -> PlanarObject:
        """The same object in its local frame (:class:`Frame`), where the planner works."""
        return self if self.local_object is None else self.local_object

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
        return parse_json(stripped, "the polygon")
    except InvalidGraspError as exc:
        raise InvalidGeometryError(
            f"could not read the polygon: not WKT and not JSON ({exc})"
        ) from None


GEOJSON_LEVELS = 3
"""A GeoJSON polygon is at most a FeatureCollection of a Feature of a geometry."""


def _from_mapping(data: Mapping[str, Any]) -> Any:
    """The geometry of a GeoJSON mapping (a geometry, a Feature or a one-feature collection)."""
    import shapely.geometry

    for _ in range(GEOJSON_LEVELS):
        kind = data.get("type")
        if kind == "FeatureCollection":
            features = data.get("features")
            if not isinstance(features, Sequence) or isinstance(features, (str, bytes)):
                raise InvalidGeometryError(
                    "a GeoJSON FeatureCollection needs a list of features, got "
                    f"{type(features).__name__}"
                )
            if len(features) != 1:
                raise InvalidGeometryError(
                    "a GeoJSON FeatureCollection must hold exactly one polygon feature, "
                    f"got {len(features)}"
                )
            if not isinstance(features[0], Mapping):
                raise InvalidGeometryError(
                    f"a GeoJSON feature must be an object, got {type(features[0]).__name__}"
                )
            data = features[0]
        elif kind == "Feature":
            geometry = data.get("geometry")
            if not isinstance(geometry, Mapping):
                raise InvalidGeometryError("the GeoJSON Feature has no geometry")
            data = geometry
        else:
            try:
                return shapely.geometry.shape(data)
            except Exception as exc:
                raise InvalidGeometryError(
                    f"could not read the GeoJSON geometry ({type(exc).__name__}: {exc})"
                ) from exc
    raise InvalidGeometryError(
        "GeoJSON nested too deeply: expected a geometry, a Feature or a FeatureCollection of one"
    )


def _from_coordinates(value: ArrayLike) -> Any:
    import shapely.geometry

    try:
        coords = numeric_array(value, "polygon coordinates")
    except InvalidGraspError as exc:
        raise InvalidGeometryError(f"{exc}: numeric (x, y) pairs are needed") from None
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
        size = path.stat().st_size
        if size > MAX_TABLE_BYTES:
            raise InvalidGeometryError(
                f"{path}: {size:,} bytes, more than {MAX_TABLE_BYTES:,} for a polygon file"
            )
        data = path.read_bytes()
    except FileNotFoundError:
        raise InvalidGeometryError(
            f"{str(path)!r} is neither WKT, GeoJSON nor an existing file"
        ) from None
    except (OSError, ValueError) as exc:  # (a folder, no permission, a NUL in the name)
        raise InvalidGeometryError(f"could not read the polygon file {str(path)!r}: {exc}") from exc
    try:
        return _load_text(decode_text(data, str(path)))
    except InvalidGraspError as exc:
        raise InvalidGeometryError(str(exc)) from None
    except InvalidGeometryError as exc:
        raise InvalidGeometryError(f"{path}: {exc}") from exc


def _single_polygon(geometry: Any) -> Any:
    """Check that ``geometry`` is one non-empty polygon with finite vertices; return it in 2-D."""
    import shapely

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
    _check_finite(np.asarray(geometry.exterior.coords, dtype=float))
    for ring in geometry.interiors:
        _check_finite(np.asarray(ring.coords, dtype=float))
    return geometry


def _check_shape(geometry: Any) -> None:
    """Check that a polygon (in its local frame) is simple, with 3 distinct vertices and an area."""
    import shapely.validation

    coords = np.asarray(geometry.exterior.coords, dtype=float)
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


def hull_indices(points: FloatArray) -> IntArray:
    """Indices into ``points`` of its counter-clockwise convex hull, without collinear vertices.

    The hull is found by monotone chain; of repeated points the first is used.
    """
    _, first = np.unique(points, axis=0, return_index=True)  # sorted by x, then y
    pts = points[first]
    scale = float(np.max(np.ptp(pts, axis=0))) ** 2
    tol = COLLINEAR_RTOL * scale

    def chain(order: range) -> list[int]:
        out: list[int] = []
        for k in order:
            p = pts[k]
            while len(out) >= 2:
                a, b = pts[out[-2]], pts[out[-1]]
                cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
                if cross > tol:
                    break
                out.pop()
            out.append(k)
        return out

    lower = chain(range(len(pts)))
    upper = chain(range(len(pts) - 1, -1, -1))
    return np.asarray(first[lower[:-1] + upper[:-1]], dtype=np.int64)


def hull_vertices(points: FloatArray) -> FloatArray:
    """Counter-clockwise convex hull of ``points`` without collinear vertices (monotone chain)."""
    return np.array(points[hull_indices(points)], dtype=float)


def _torque_weights(lam: float | str | None, rho: float, scale: float) -> tuple[float, float]:
    """The torque weight in the user's frame and in the local one (lengths divided by ``scale``)."""
    if lam is None or (isinstance(lam, str) and lam == "auto"):
        return torque_weight(rho * scale), torque_weight(rho)
    if isinstance(lam, str):
        raise InvalidGraspError(f"lam={bounded_repr(lam)}: give a number >= 0, 'auto' or None")
    user = real_number(lam, "lam", minimum=0.0)
    local = user * scale * scale
    if not math.isfinite(local) or (user > 0 and local < TORQUE_WEIGHT_RANGE[0]):
        raise InvalidGraspError(
            f"lam={user:g} times the squared size of the polygon ({scale:g}^2) is not a "
            "normal float; express the polygon in a unit of length nearer its size"
        )
    return user, local


def as_planar_object(shape: Any, lam: float | str | None = None) -> PlanarObject:
    r"""Read and validate a polygon and set up its object frame.

    The checks, the convex hull and the centroid are computed in the polygon's local frame
    (:class:`Frame`), which the returned object keeps (:meth:`PlanarObject.local`); its own
    vertices are the user's (hull vertices are input vertices) and its centroid is the local one
    mapped back.

    Parameters
    ----------
    shape : shapely Polygon, sequence of (x, y), str, Path or mapping
        The polygon (see the module docstring for the accepted forms).
    lam : float, "auto" or None
        Torque weight :math:`\lambda`; default (``None`` or ``"auto"``) :math:`1/\rho^2`.

    Raises
    ------
    InvalidGeometryError
        Fewer than 3 distinct vertices, zero area, self-intersection, NaN/inf, unreadable text.
    InvalidGraspError
        A bad ``lam``, or a polygon so small or large that :math:`1/\rho^2` is not a float.

    Examples
    --------
    >>> obj = as_planar_object("POLYGON ((0 0, 2 0, 1 0.2, 2 1, 0 1, 0 0))")
    >>> obj.n, obj.notes[0].split(":")[0]
    (4, 'the polygon is not convex')
    """
    import shapely

    polygon = _single_polygon(_to_geometry(shape))
    exterior = np.asarray(polygon.exterior.coords, dtype=float)[:-1]
    frame = Frame.of(exterior)
    local_polygon = shapely.transform(polygon, frame.to_local)
    _check_shape(local_polygon)
    local_exterior = np.asarray(local_polygon.exterior.coords, dtype=float)[:-1]
    hull = hull_indices(local_exterior)
    notes: list[str] = []
    if len(polygon.interiors):
        notes.append(
            f"{len(polygon.interiors)} hole(s) ignored for contact (they still move the centroid)"
        )
    distinct = np.unique(local_exterior, axis=0).shape[0]
    if float(local_polygon.convex_hull.area) > float(abs(_signed_area(local_exterior))) * (
        1.0 + CONVEX_RTOL
    ):
        notes.append(
            f"the polygon is not convex: planned on its convex hull ({hull.shape[0]} of "
            f"{exterior.shape[0]} vertices; the paper, §5.2)"
        )
    elif hull.shape[0] < distinct:
        notes.append(f"{distinct - hull.shape[0]} collinear vertex(es) dropped")
    local_vertices = local_exterior[hull]
    local_centroid = np.array(local_polygon.centroid.coords[0], dtype=float)
    local_rho = characteristic_length(local_vertices, local_centroid)
    lam_user, lam_local = _torque_weights(lam, local_rho, frame.scale)
    user_vertices, user_centroid = exterior[hull], frame.to_user(local_centroid[None, :])[0]
    for arr in (local_vertices, local_centroid, user_vertices, user_centroid):
        arr.setflags(write=False)
    local = PlanarObject(
        local_vertices, local_centroid, lam_local, local_rho, local_polygon, tuple(notes), frame
    )
    return PlanarObject(
        user_vertices,
        user_centroid,
        lam_user,
        local_rho * frame.scale,
        polygon,
        tuple(notes),
        local_object=local,
    )


def _signed_area(points: FloatArray) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


__all__ = ["Frame", "PlanarObject", "as_planar_object", "hull_indices", "hull_vertices"]
