"""The one exception type of the engram client.

Every failure of a call, whichever side it happened on, is raised as an
:class:`EngramError` carrying a code name in the server's vocabulary (Abseil
status names such as ``INVALID_ARGUMENT``), a message and, when the server
answered, the HTTP status. A robot controller therefore needs one ``except``
clause, and can still tell "the server said no" (``http_status`` is set)
from "there is no server" (``http_status is None``).
"""

from __future__ import annotations

from typing import Optional

__all__ = ["EngramError", "code_for_http_status"]

# The inverse of the server's table from code to HTTP status (api/errors.h),
# used when an answer carries no JSON error body (a proxy's 502, say).
_CODE_FOR_HTTP_STATUS = {
    400: "INVALID_ARGUMENT",
    401: "UNAUTHENTICATED",
    403: "PERMISSION_DENIED",
    404: "NOT_FOUND",
    409: "ALREADY_EXISTS",
    413: "RESOURCE_EXHAUSTED",
    499: "CANCELLED",
    500: "INTERNAL",
    501: "UNIMPLEMENTED",
    503: "UNAVAILABLE",
    504: "DEADLINE_EXCEEDED",
}


def code_for_http_status(http_status: int) -> str:
    """The code name a bare HTTP status stands for (``UNKNOWN`` if none)."""
    return _CODE_FOR_HTTP_STATUS.get(http_status, "UNKNOWN")


class EngramError(Exception):
    """A failed call to engramd.

    Attributes:
        code: the server's code name (``INVALID_ARGUMENT``, ``NOT_FOUND``,
            ``UNAUTHENTICATED``, ...). Failures with no answer at all are
            ``UNAVAILABLE`` (cannot connect, connection lost) or
            ``DEADLINE_EXCEEDED`` (no answer within the timeout).
        message: the server's message. For a bad request it starts with the
            JSON pointer of the offending field, e.g.
            ``"/cloud/data: 2 points; at least 3 are needed"``.
        http_status: the HTTP status of the answer, or None when there was
            no answer (see :attr:`connection_failed`).
        method, path: the request that failed.
    """

    def __init__(
        self,
        code: str,
        message: str,
        http_status: Optional[int] = None,
        method: str = "",
        path: str = "",
    ) -> None:
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message
        self.http_status = http_status
        self.method = method
        self.path = path

    @property
    def connection_failed(self) -> bool:
        """True when the server never answered (down, unreachable, timeout)."""
        return self.http_status is None

    @property
    def field(self) -> Optional[str]:
        """The JSON pointer the server's message names, if it names one.

        ``"/cloud/points/3/1: not a finite number"`` gives
        ``"/cloud/points/3/1"``; a message that does not start with a
        pointer gives None.
        """
        if not self.message.startswith("/"):
            return None
        head, sep, _ = self.message.partition(":")
        return head if sep and " " not in head else None

    def __repr__(self) -> str:
        return (
            f"EngramError(code={self.code!r}, message={self.message!r}, "
            f"http_status={self.http_status!r})"
        )
