"""End-effector poses: a position and a unit quaternion (x, y, z, w).

The quaternion order is ROS's (x, y, z, w), as on the wire
(``{"position": [x, y, z], "orientation": [qx, qy, qz, qw]}``). A pose is
expressed in the frame of the request's cloud; for a taught grasp it is X_WG,
the gripper frame G in the cloud's frame W, with the gripper approaching
along its +z axis. Immutable values: thread-safe.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, NamedTuple, Sequence, Tuple, Union

__all__ = ["Pose", "as_pose", "vector"]


def vector(values: Sequence[float], name: str, n: int = 3) -> Tuple[float, ...]:
    """``values`` as ``n`` finite floats.

    Raises:
        TypeError: not a sequence of numbers.
        ValueError: the wrong count, or a value that is not finite; the
            message names ``name``.
    """
    try:
        out = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected {n} numbers") from None
    if len(out) != n:
        raise ValueError(f"{name}: {len(out)} numbers; expected {n}")
    for v in out:
        if not math.isfinite(v):
            raise ValueError(f"{name}: {v} is not finite")
    return out


class Pose(NamedTuple):
    """A position (metres) and an orientation quaternion (x, y, z, w)."""

    position: Tuple[float, float, float]
    orientation: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def to_json(self) -> dict:
        """The wire form."""
        return {"position": list(self.position),
                "orientation": list(self.orientation)}

    @classmethod
    def from_json(cls, value: Mapping[str, Any]) -> "Pose":
        """From the wire form (as in a grasp plan's answer)."""
        return as_pose(value)

    @classmethod
    def approaching(cls, position: Sequence[float],
                    direction: Sequence[float]) -> "Pose":
        """A gripper pose at ``position`` whose +z axis (the approach axis
        of a taught grasp) points along ``direction``; the rotation about
        that axis is arbitrary but fixed. E.g. a top-down grasp above an
        object's box centre ``c`` on a table with up direction ``n``:
        ``Pose.approaching(c + 0.1 * n, -n)``.

        Raises:
            ValueError: a zero ``direction`` or non-finite values.
        """
        p = vector(position, "position")
        d = vector(direction, "direction")
        length = math.sqrt(sum(v * v for v in d))
        if length < 1e-12:
            raise ValueError("direction: must not be zero")
        z = [v / length for v in d]
        helper = [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0]
        x = _cross(helper, z)
        norm = math.sqrt(sum(v * v for v in x))
        x = [v / norm for v in x]
        y = _cross(z, x)
        return cls(p, _quaternion_of_columns(x, y, z))  # type: ignore[arg-type]


def _cross(a: Sequence[float], b: Sequence[float]) -> Tuple[float, ...]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def _quaternion_of_columns(x: Sequence[float], y: Sequence[float],
                           z: Sequence[float]) -> Tuple[float, ...]:
    """The unit quaternion (x, y, z, w) of the rotation with columns x, y,
    z (Shepperd's method)."""
    m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s,
             (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s,
             (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2])
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s,
             (m[0][2] - m[2][0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1])
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s,
             (m[1][0] - m[0][1]) / s)
    norm = math.sqrt(sum(v * v for v in q))
    return tuple(v / norm for v in q)


PoseLike = Union[Pose, Tuple[Sequence[float], Sequence[float]],
                 Mapping[str, Sequence[float]]]


def as_pose(value: PoseLike, name: str = "pose") -> Pose:
    """A Pose from a Pose, a ``(position, quaternion_xyzw)`` pair or a dict
    with ``position`` and ``orientation``.

    The quaternion must have a norm within 1e-3 of 1 (the server's rule).

    Raises:
        TypeError, ValueError: the message names the part that is wrong
        (``pose.position``, ``pose.orientation``).
    """
    if isinstance(value, Mapping):
        try:
            position, orientation = value["position"], value["orientation"]
        except KeyError as e:
            raise ValueError(f"{name}: missing {e.args[0]!r}") from None
    else:
        try:
            position, orientation = value
        except (TypeError, ValueError):
            raise TypeError(f"{name}: expected (position, orientation) or a "
                            "dict with 'position' and 'orientation'") from None
    p = vector(position, f"{name}.position", 3)
    q = vector(orientation, f"{name}.orientation", 4)
    norm = math.sqrt(sum(v * v for v in q))
    if abs(norm - 1.0) > 1e-3:
        raise ValueError(f"{name}.orientation: quaternion norm {norm:.6g}; it "
                         "must be a unit quaternion (x, y, z, w)")
    return Pose(p, q)  # type: ignore[arg-type]
