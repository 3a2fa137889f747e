"""Point clouds on the wire.

engramd accepts a cloud in four encodings (docs/api.md, api/cloud.h):

* ``points``: JSON numbers, ``[[x, y, z], ...]`` or ``[[x, y, z, r, g, b], ...]``;
* ``xyz32`` / ``xyzrgb32``: base64 of little-endian float32 x, y, z (and r, g,
  b in 0..255) per point, compact and exact for float32 sensors;
* ``pcd``: base64 of a whole PCD file, parsed by the server.

:class:`Cloud` holds one cloud already encoded, built from whatever a robot
controller has at hand: a list of tuples, an ``array.array`` or ``bytes``
buffer of float32, a NumPy array (when NumPy is installed; it is optional)
or a PCD file. Coordinates are metres, in the frame named by ``frame``; poses
in answers come back in that frame. A Cloud is immutable, so it can be
shared between threads and sent any number of times.
"""

from __future__ import annotations

import array
import base64
import os
import sys
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

__all__ = ["Cloud", "as_cloud", "CloudLike", "decode_points"]

_ENCODINGS = ("points", "xyz32", "xyzrgb32", "pcd")

# Anything as_cloud accepts.
CloudLike = Union["Cloud", Sequence[Sequence[float]], bytes, bytearray,
                  memoryview, "array.array[float]", str, "os.PathLike[str]",
                  Any]


def _little_endian_float32(values: "array.array[float]") -> bytes:
    if values.typecode != "f":
        values = array.array("f", values)
    if sys.byteorder == "big":
        values = array.array("f", values)
        values.byteswap()
    return values.tobytes()


def _is_numpy_array(value: Any) -> bool:
    return type(value).__module__ == "numpy" and hasattr(
        value, "__array_interface__")


class Cloud:
    """One point cloud, encoded for a request.

    Build it with one of the ``from_*`` class methods (or :func:`as_cloud`),
    never from the constructor's arguments directly.
    """

    __slots__ = ("_encoding", "_frame", "_payload", "_count")

    def __init__(self, encoding: str, payload: Any, frame: str = "world",
                 count: Optional[int] = None) -> None:
        if encoding not in _ENCODINGS:
            raise ValueError(f"encoding: {encoding!r} is not one of "
                             f"{', '.join(_ENCODINGS)}")
        if not isinstance(frame, str) or not frame:
            raise ValueError("frame: must be a non-empty string")
        self._encoding = encoding
        self._frame = frame
        self._payload = payload
        self._count = count

    @property
    def encoding(self) -> str:
        """``points``, ``xyz32``, ``xyzrgb32`` or ``pcd``."""
        return self._encoding

    @property
    def frame(self) -> str:
        """The frame the coordinates are expressed in."""
        return self._frame

    @property
    def count(self) -> Optional[int]:
        """Number of points, or None for a PCD file (the server counts)."""
        return self._count

    def with_frame(self, frame: str) -> "Cloud":
        """The same points, said to be in ``frame``."""
        return Cloud(self._encoding, self._payload, frame, self._count)

    def to_json(self) -> Dict[str, Any]:
        """The cloud object of a request body."""
        if self._encoding == "points":
            return {"frame": self._frame, "points": self._payload}
        return {
            "frame": self._frame,
            "encoding": self._encoding,
            "data": base64.b64encode(self._payload).decode("ascii"),
        }

    def __repr__(self) -> str:
        n = "?" if self._count is None else str(self._count)
        return f"Cloud({self._encoding}, {n} points, frame={self._frame!r})"

    # ---- constructors ----

    @classmethod
    def from_points(
        cls,
        points: Iterable[Sequence[float]],
        frame: str = "world",
        colors: Optional[Iterable[Sequence[float]]] = None,
        encoding: str = "xyz32",
    ) -> "Cloud":
        """A cloud from rows ``(x, y, z)`` or ``(x, y, z, r, g, b)``.

        Args:
            points: rows of 3 numbers (metres), or of 6 with colour 0..255.
            frame: the frame the coordinates are in.
            colors: optional ``(r, g, b)`` per point (rows of 3 only).
            encoding: ``xyz32`` (float32, the default; coloured clouds go as
                ``xyzrgb32``) or ``points`` (JSON numbers, full double
                precision).

        Raises:
            ValueError: rows of mixed or wrong width, colours whose count
                differs from the points', an unknown encoding.
            TypeError: a value that is not a number.
        """
        if encoding not in ("xyz32", "xyzrgb32", "points"):
            raise ValueError(f"encoding: {encoding!r} must be xyz32, "
                             "xyzrgb32 or points for rows of numbers")
        rows: List[List[float]] = []
        width = None
        for i, row in enumerate(points):
            try:
                values = [float(v) for v in row]
            except (TypeError, ValueError) as e:
                raise TypeError(f"points[{i}]: not a row of numbers ({e})"
                                ) from None
            if len(values) not in (3, 6):
                raise ValueError(f"points[{i}]: {len(values)} values; a row "
                                 "is x, y, z or x, y, z, r, g, b")
            if width is None:
                width = len(values)
            elif len(values) != width:
                raise ValueError(f"points[{i}]: {len(values)} values, but "
                                 f"points[0] has {width}")
            rows.append(values)
        if colors is not None:
            if width == 6:
                raise ValueError("colors: the rows already carry r, g, b")
            color_rows = [list(c) for c in colors]
            if len(color_rows) != len(rows):
                raise ValueError(f"colors: {len(color_rows)} colours for "
                                 f"{len(rows)} points")
            for i, c in enumerate(color_rows):
                if len(c) != 3:
                    raise ValueError(f"colors[{i}]: {len(c)} values; a colour "
                                     "is r, g, b")
                rows[i].extend(float(v) for v in c)
            width = 6
        colored = width == 6
        if encoding == "points":
            payload: Any = [
                r[:3] + [int(round(v)) for v in r[3:]] if colored else r
                for r in rows
            ]
            return cls("points", payload, frame, len(rows))
        flat = array.array("f", (v for r in rows for v in r))
        return cls("xyzrgb32" if colored else "xyz32",
                   _little_endian_float32(flat), frame, len(rows))

    @classmethod
    def from_buffer(
        cls,
        buffer: Union[bytes, bytearray, memoryview, "array.array[float]"],
        frame: str = "world",
        with_color: bool = False,
    ) -> "Cloud":
        """A cloud from a flat buffer of float32 values.

        Args:
            buffer: ``x, y, z`` (or ``x, y, z, r, g, b``) per point. An
                ``array.array`` of any float type is converted to
                little-endian float32; ``bytes``/``bytearray``/``memoryview``
                must already be little-endian float32.
            frame: the frame the coordinates are in.
            with_color: six values per point instead of three.

        Raises:
            ValueError: a byte count that is not a whole number of points.
            TypeError: an object without the buffer protocol.
        """
        stride = 24 if with_color else 12
        if isinstance(buffer, array.array):
            if buffer.typecode not in ("f", "d"):
                raise TypeError(f"buffer: array typecode {buffer.typecode!r}; "
                                "use 'f' (float32) or 'd' (float64)")
            data = _little_endian_float32(buffer)
        else:
            try:
                data = bytes(memoryview(buffer).cast("B"))
            except TypeError:
                raise TypeError("buffer: expected bytes, bytearray, memoryview "
                                f"or array.array, got {type(buffer).__name__}"
                                ) from None
        if len(data) % stride != 0:
            raise ValueError(f"buffer: {len(data)} bytes is not a whole number "
                             f"of {stride}-byte points")
        return cls("xyzrgb32" if with_color else "xyz32", data, frame,
                   len(data) // stride)

    @classmethod
    def from_numpy(cls, points: Any, frame: str = "world") -> "Cloud":
        """A cloud from a NumPy array of shape (N, 3), or (N, 6) with colour.

        Any numeric dtype; it is sent as little-endian float32.

        Raises:
            ImportError: NumPy is not installed.
            ValueError: another shape.
        """
        import numpy as np  # optional dependency

        a = np.asarray(points)
        if a.ndim != 2 or a.shape[1] not in (3, 6):
            raise ValueError(f"points: shape {a.shape}; expected (N, 3) or "
                             "(N, 6)")
        data = np.ascontiguousarray(a, dtype="<f4").tobytes()
        return cls("xyzrgb32" if a.shape[1] == 6 else "xyz32", data, frame,
                   int(a.shape[0]))

    @classmethod
    def from_pcd(cls, source: Union[str, "os.PathLike[str]", bytes],
                 frame: str = "world") -> "Cloud":
        """A cloud from a PCD file (ascii, binary or binary_compressed).

        Args:
            source: a path, or the file's bytes. The server parses it.
            frame: the frame the coordinates are in.

        Raises:
            OSError: the file cannot be read.
            ValueError: the bytes do not start like a PCD file.
        """
        if isinstance(source, (bytes, bytearray)):
            data = bytes(source)
            name = "pcd"
        else:
            name = os.fspath(source)
            with open(name, "rb") as f:
                data = f.read()
        head = data[:64].lstrip()
        if not (head.startswith(b"#") or head.startswith(b"VERSION") or
                head.startswith(b"FIELDS")):
            raise ValueError(f"{name}: not a PCD file (no PCD header)")
        return cls("pcd", data, frame, None)


def as_cloud(value: CloudLike, frame: str = "world",
             encoding: str = "xyz32") -> Cloud:
    """Turns what a caller passed as a cloud into a :class:`Cloud`.

    Accepts a Cloud (returned as is), a path to a ``.pcd`` file, a NumPy
    array, a float32 buffer (``bytes``, ``bytearray``, ``memoryview``,
    ``array.array``) or rows of numbers. ``frame`` and ``encoding`` apply
    to the values that are not already a Cloud.

    Raises:
        ValueError, TypeError: as the ``Cloud.from_*`` constructors.
    """
    if isinstance(value, Cloud):
        return value
    if isinstance(value, (str, os.PathLike)):
        path = os.fspath(value)
        if not path.lower().endswith(".pcd"):
            raise ValueError(f"{path}: only .pcd files can be sent as they "
                             "are (the engram CLI also reads PLY)")
        return Cloud.from_pcd(path, frame)
    if _is_numpy_array(value):
        return Cloud.from_numpy(value, frame)
    if isinstance(value, (bytes, bytearray, memoryview, array.array)):
        return Cloud.from_buffer(value, frame)
    return Cloud.from_points(value, frame, encoding=encoding)



def decode_points(answer: Dict[str, Any]) -> List[Sequence[float]]:
    """The points of a cloud in an answer (``{"encoding": "xyz32" or
    "xyzrgb32", "data": "<base64>"}``, as ``Client.latest_scene`` returns):
    rows ``(x, y, z)`` or ``(x, y, z, r, g, b)``.

    Raises:
        ValueError: another encoding, or data that is not whole points.
    """
    encoding = answer.get("encoding")
    if encoding not in ("xyz32", "xyzrgb32"):
        raise ValueError(f"encoding: {encoding!r}; expected xyz32 or "
                         "xyzrgb32")
    width = 3 if encoding == "xyz32" else 6
    data = base64.b64decode(answer.get("data", ""))
    if len(data) % (4 * width) != 0:
        raise ValueError(f"data: {len(data)} bytes is not a whole number of "
                         f"{4 * width}-byte points")
    values = array.array("f")
    values.frombytes(data)
    if sys.byteorder == "big":
        values.byteswap()
    return [tuple(values[i:i + width]) for i in range(0, len(values), width)]
