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
