"""engram_client.Client: the Python client of engramd's HTTP/JSON API.

One method per operation of docs/api.md. Requests and answers are plain
JSON (answers come back as ``dict``); clouds are anything
:func:`engram_client.as_cloud` accepts, sent as little-endian float32 by
default; poses are ``(position, quaternion_xyzw)`` pairs or
:class:`engram_client.Pose`. Every failure raises
:class:`engram_client.EngramError` with the server's code and message.

Transport: the standard library's ``http.client``, one keep-alive connection
per Client (with TCP_NODELAY), a timeout on every socket operation, and
retries with exponential backoff on HTTP 503 only (the server is busy or
its database is locked); nothing else is retried, so a teach is never sent
twice. A connection the server closed while idle is reopened before use.

A Client is not thread-safe: use one per thread (they are cheap).
"""

from __future__ import annotations

import http.client
import json
import socket
import time
import urllib.parse
from typing import (Any, Dict, Iterable, List, Mapping, Optional, Sequence,
                    Tuple)

from engram_client.cloud import CloudLike, as_cloud
from engram_client.errors import EngramError, code_for_http_status
from engram_client.pose import PoseLike, as_pose, vector

__all__ = ["Client", "DEFAULT_URL"]

DEFAULT_URL = "http://127.0.0.1:8080"

Json = Dict[str, Any]


def _segment(name: str, what: str) -> str:
    if not isinstance(name, str) or not name:
        raise ValueError(f"{what}: must be a non-empty string")
    return urllib.parse.quote(name, safe="")


class Client:
    """A connection to one engramd.

    Args:
        url: the server, ``http://host:port`` (``https://`` works too); a
            path after the port is a prefix for every route (a reverse
            proxy's mount point).
        token: the bearer token (``Authorization: Bearer <token>``); None
            sends no token (servers started with ``--no-auth``).
        timeout: seconds for connecting and for each socket read or write.
        retries: how many times a request answered with 503 is sent again.
        retry_backoff: seconds before the first retry; doubled each time
            (a ``Retry-After`` header from the server takes precedence, up to
            ``max_retry_delay``).
        max_retry_delay: upper bound of one wait between retries, seconds.
        encoding: how clouds given as rows of numbers are sent: ``xyz32``
            (float32, default) or ``points`` (JSON numbers, exact doubles).
        read_your_writes: every request carries ``X-Engram-After-Change``
            with the newest change this client's own writes made
            (``last_change``), so that whichever replica of a fleet answers
            has applied them (docs/fleet.md). ``read_after`` sets a floor
            of its own (another client's change); a replica that has not
            applied it within its bound answers 503, retried as any 503.

    Raises:
        ValueError: a URL that is not http(s)://host[:port][/prefix], or a
            bad option.
    """

    def __init__(
        self,
        url: str = DEFAULT_URL,
        token: Optional[str] = None,
        *,
        timeout: float = 30.0,
        retries: int = 3,
        retry_backoff: float = 0.2,
        max_retry_delay: float = 5.0,
        encoding: str = "xyz32",
        read_your_writes: bool = False,
    ) -> None:
        parts = urllib.parse.urlsplit(url)
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise ValueError(f"url: {url!r} is not http://host:port")
        if parts.query or parts.fragment:
            raise ValueError(f"url: {url!r} must not have a query or fragment")
        try:
            port = parts.port
        except ValueError:
            raise ValueError(f"url: {url!r} has a bad port") from None
        if not timeout > 0:
            raise ValueError("timeout: must be positive")
        if retries < 0:
            raise ValueError("retries: must be 0 or more")
        if encoding not in ("xyz32", "points"):
            raise ValueError("encoding: must be xyz32 or points")
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = float(timeout)
        self.retries = int(retries)
        self.retry_backoff = float(retry_backoff)
        self.max_retry_delay = float(max_retry_delay)
        self.encoding = encoding
        self.read_your_writes = bool(read_your_writes)
        #: The newest change id a write answer carried (X-Engram-Change).
        self.last_change = 0
        #: Requests wait for this change (X-Engram-After-Change); 0: none.
        self.read_after = 0
        self._https = parts.scheme == "https"
        self._host = parts.hostname
        self._port = port or (443 if self._https else 80)
        self._prefix = parts.path.rstrip("/")
        self._conn: Optional[http.client.HTTPConnection] = None
        self._requests_on_conn = 0
        self._last_used = 0.0

    # ---- lifetime ----

    def close(self) -> None:
        """Closes the keep-alive connection (a later call reopens one)."""
        if self._conn is not None:
            self._conn.close()
        self._conn = None
        self._requests_on_conn = 0

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown: nothing left to close
            pass

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Client({self.url!r})"

    # ---- server ----

    def health(self) -> Json:
        """``GET /healthz``: ``{"status": "ok"}``; needs no token."""
        return self._call("GET", "/healthz")

    def info(self) -> Json:
        """``GET /v1/info``: version, descriptor and learner parameters,
        limits, counts, and who the token belongs to."""
        return self._call("GET", "/v1/info")

    def metrics(self) -> str:
        """``GET /metrics``: the Prometheus text."""
        return self._call("GET", "/metrics", text=True)

    # ---- categories ----

    def recognize(self, cloud: CloudLike, *,
                  table_normal: Optional[Sequence[float]] = None,
                  top: int = 5, frame: str = "world") -> Json:
        """ask-category (``POST /v1/recognize``).

        Returns ``{"category", "known", "nearest", "confidence",
        "novelty", "scores": [{"category", "posterior", "log_likelihood"}],
        "affordance": {"name", "known", "distance"}, "object":
        {"box_center", "box_dimensions", "points"}, "frame"}``:
        ``category`` is ``"Unknown"`` (``known`` false) for an object of no
        taught category, ``nearest`` the best category all the same, and
        ``confidence`` the probability that the answer is right. With
        nothing taught yet ``category`` is null and ``reason`` says why.

        Args:
            cloud: the object's points (see :func:`as_cloud`).
            table_normal: the table's up direction in the cloud's frame, for
                the affordance (default +z).
            top: how many categories ``scores`` lists (1..100).
            frame: the frame of ``cloud`` if it is not already a Cloud.
        """
        body: Json = {"cloud": self._cloud(cloud, frame), "top": int(top)}
        if table_normal is not None:
            body["table_normal"] = list(vector(table_normal, "table_normal"))
        return self._call("POST", "/v1/recognize", body)

    def teach(self, category: str, cloud: CloudLike, *,
              frame: str = "world") -> Json:
        """teach-category: this view is a ``category`` (created if new).

        Returns ``{"view_id", "category", "correction": false,
        "created_category", "category_views"}``.
        """
        return self._teach_view(category, cloud, frame, correction=False)

    def correct(self, category: str, cloud: CloudLike, *,
                frame: str = "world") -> Json:
        """correct-category: the answer about this view was wrong, it is a
        ``category``. The view is added to it, marked as a correction."""
        return self._teach_view(category, cloud, frame, correction=True)

    def categories(self) -> Json:
        """``GET /v1/categories``: ``{"categories": [{"name", "views",
        "corrections"}], "total_views"}``."""
        return self._call("GET", "/v1/categories")

    def category(self, name: str) -> Json:
        """``GET /v1/categories/{name}``: ``{"name", "views", "corrections",
        "view_list": [{"id", "points", "points_used", "frame", "correction",
        "taught_by", "taught_at"}]}``. NOT_FOUND if unknown."""
        return self._call("GET", "/v1/categories/" + _segment(name, "name"))

    def delete_category(self, name: str) -> Json:
        """``DELETE /v1/categories/{name}`` (admin): forgets the category and
        its views. Returns ``{"deleted", "views_removed"}``."""
        return self._call("DELETE", "/v1/categories/" + _segment(name, "name"))

    # ---- affordances and grasps ----

    def teach_affordance(self, affordance: str, cloud: CloudLike, *,
                         table_normal: Optional[Sequence[float]] = None,
                         frame: str = "world") -> Json:
        """teach-affordance: this object, in its current pose on the table,
        affords ``affordance``. Returns ``{"instance_id", "affordance",
        "affordance_instances"}``."""
        body: Json = {"cloud": self._cloud(cloud, frame)}
        if table_normal is not None:
            body["table_normal"] = list(vector(table_normal, "table_normal"))
        return self._call(
            "POST",
            "/v1/affordances/" + _segment(affordance, "affordance") + "/views",
            body)

    def affordances(self) -> Json:
        """``GET /v1/affordances``: ``{"affordances": [{"name", "instances",
        "grasp_templates"}], "instances", "unknown_threshold"}``."""
        return self._call("GET", "/v1/affordances")

    def teach_grasp(self, affordance: str, cloud: CloudLike, pose: PoseLike,
                    *, table_normal: Optional[Sequence[float]] = None,
                    frame: str = "world") -> Json:
        """teach-grasp: ``pose`` (X_WG, the end-effector pose in the cloud's
        frame, approaching along its +z) grasps this object.

        Returns ``{"template_id", "affordance", "key_point", "radius"}``.
        FAILED_PRECONDITION (400) when the pose does not point at the object.
        """
        body: Json = {
            "cloud": self._cloud(cloud, frame),
            "affordance": affordance,
            "pose": as_pose(pose).to_json(),
        }
        if table_normal is not None:
            body["table_normal"] = list(vector(table_normal, "table_normal"))
        return self._call("POST", "/v1/grasps", body)

    def grasps(self) -> Json:
        """``GET /v1/grasps``: ``{"grasps": [{"id", "affordance", "points",
        "frame", "pose", "table_normal", "taught_by", "taught_at"}]}``."""
        return self._call("GET", "/v1/grasps")

    def plan_grasp(
        self,
        cloud: CloudLike,
        *,
        table_normal: Optional[Sequence[float]] = None,
        affordance: Optional[str] = None,
        base: Optional[Sequence[float]] = None,
        max_reach: Optional[float] = None,
        box_min: Optional[Sequence[float]] = None,
        box_max: Optional[Sequence[float]] = None,
        frame: str = "world",
    ) -> Json:
        """grasp (``POST /v1/grasps/plan``): where should the gripper go?

        Args:
            cloud: the target object.
            table_normal: the table's up direction (default +z).
            affordance: use this affordance's templates instead of
                recognising it.
            base, max_reach: reachable = within ``max_reach`` metres of
                ``base`` (both or neither).
            box_min, box_max: reachable = inside this box (both or neither).

        Returns ``{"found", "reason", "affordance", "grasp": {"pose",
        "key_point", "template_id", "score"}, "alternatives", "frame"}``;
        ``found`` is false, with a plain ``reason``, when there is no
        template, the affordance is Unknown or nothing is reachable.
        """
        body: Json = {"cloud": self._cloud(cloud, frame)}
        if table_normal is not None:
            body["table_normal"] = list(vector(table_normal, "table_normal"))
        if affordance is not None:
            body["affordance"] = affordance
        workspace = self._workspace(base, max_reach, box_min, box_max)
        if workspace:
            body["workspace"] = workspace
        return self._call("POST", "/v1/grasps/plan", body)

    # ---- scenes and tracked objects (a robot's working memory) ----

    def post_scene(
        self,
        robot: str,
        cloud: CloudLike,
        width: Optional[int] = None,
        height: Optional[int] = None,
        sensor_pose: Optional[PoseLike] = None,
        table_normal: Optional[Sequence[float]] = None,
        include_indices: bool = False,
        *,
        frame: str = "world",
        viewpoint: Optional[Sequence[float]] = None,
    ) -> Json:
        """``POST /v1/robots/{robot}/scenes``: what ``robot``'s camera sees.

        The server finds the table and the objects on it, tracks them in the
        robot's working memory and recognises them.

        Args:
            robot: the robot's name (``[A-Za-z0-9_.-]``, as the API's names).
            cloud: the whole scene (see :func:`as_cloud`). An organized cloud
                (``width`` * ``height`` points, row-major) keeps its NaN
                points (no return) so that indices are pixel indices; rows
                of numbers then always go as ``xyz32`` (JSON has no NaN). A
                PCD file carries its own width and height.
            width, height: the organized layout (both or neither).
            sensor_pose: X_WS, the sensor's pose in a gravity-aligned world
                frame W, for a cloud in the sensor's own frame: it gives the
                up direction.
            table_normal: the table's up direction in the cloud's frame.
            include_indices: each object also lists the indices of its points
                in ``cloud`` (an image mask for organized clouds).
            frame: the frame of ``cloud`` if it is not already a Cloud.
            viewpoint: where the sensor was, in the cloud's frame, for a
                cloud that is not in the sensor's own frame (a robot's base
                frame; give ``table_normal`` in that frame too). Default: the
                origin.

        Returns ``{"robot", "epoch", "frame", "table": {"normal", "point"} or
        None,
        "objects": [{"track_id", "box": {"center", "dimensions",
        "orientation"}, "points", "category", "confidence", "scores",
        "affordance", "first_frame", "last_frame", "missed"}], "timing_ms"}``;
        ``table`` is None (and ``objects`` empty) when no table is found.
        ``epoch`` names the robot's working memory on the server that
        answered: pass it back (``epoch=``) with a TrackID of this answer and
        the server answers 409 ``ABORTED`` ("stale epoch: ...") instead of
        acting on another object once that memory is gone (a restart, a
        failover to another replica; docs/fleet.md).
        """
        if (width is None) != (height is None):
            raise ValueError("width and height: give both or neither")
        organized = width is not None
        encoding = "xyz32" if organized else self.encoding
        wire = as_cloud(cloud, frame, encoding).to_json()
        if organized:
            wire["width"] = int(width)  # type: ignore[arg-type]
            wire["height"] = int(height)  # type: ignore[arg-type]
        body: Json = {"cloud": wire}
        if sensor_pose is not None:
            body["sensor_pose"] = as_pose(sensor_pose, "sensor_pose").to_json()
        if table_normal is not None:
            body["table_normal"] = list(vector(table_normal, "table_normal"))
        if viewpoint is not None:
            body["viewpoint"] = list(vector(viewpoint, "viewpoint"))
        if include_indices:
            body["include_indices"] = True
        return self._call("POST", self._robot_path(robot) + "/scenes", body)

    def robots(self) -> Json:
        """``GET /v1/robots``: ``{"robots": [{"robot", "frames", "objects",
        "updated"}]}``, the robots that have sent scenes."""
        return self._call("GET", "/v1/robots")

    def objects(self, robot: str) -> Json:
        """``GET /v1/robots/{robot}/objects``: the robot's world model,
        ``{"robot", "epoch", "frame", "objects": [Object...]}`` (objects as in
        :meth:`post_scene`; ``missed`` > 0 for a track not seen in the latest
        frames, kept a few frames). NOT_FOUND for a robot that has sent no
        scene."""
        return self._call("GET", self._robot_path(robot) + "/objects")

    def object(self, robot: str, track_id: int, *,
               epoch: Optional[str] = None) -> Json:
        """``GET /v1/robots/{robot}/objects/{track_id}``: one tracked object,
        with the ``epoch`` of the robot's working memory. NOT_FOUND naming
        the robot or the track; with ``epoch`` (sent as ``?epoch=``), 409
        ``ABORTED`` when it is not the current one."""
        path = self._track_path(robot, track_id)
        if epoch is not None:
            path += "?epoch=" + urllib.parse.quote(str(epoch), safe="")
        return self._call("GET", path)

    def latest_scene(self, robot: str,
                     after: Optional[int] = None) -> Optional[Json]:
        """``GET /v1/robots/{robot}/scene``: the latest scene for display,
        ``{"frame", "encoding": "xyzrgb32", "count", "data"}`` (base64,
        voxel-downsampled to at most 60,000 points; :func:`decode_points`
        gives the rows). With ``after`` equal to the latest frame the server
        answers 204 and this returns None (cheap polling)."""
        path = self._robot_path(robot) + "/scene"
        if after is not None:
            if isinstance(after, bool) or not isinstance(after, int) or \
                    after < 0:
                raise ValueError("after: must be a frame number >= 0")
            path += f"?after={after}"
        return self._call("GET", path, allow_empty=True)

    # Every by-TrackID call takes ``epoch``: the ``epoch`` of the scene
    # answer the TrackID came from. Given, the server refuses the call with
    # 409 ``ABORTED`` ("stale epoch: ...") when the robot's working memory
    # is no longer that one; omitted, it acts on whatever track has the
    # number now.

    def teach_track(self, robot: str, track_id: int, category: str,
                    correction: bool = False, *,
                    epoch: Optional[str] = None) -> Json:
        """teach-category (or correct-category with ``correction``) by
        TrackID, with the track's latest view. Answers as :meth:`teach`."""
        body: Json = {"category": category, "correction": bool(correction)}
        return self._call("POST",
                          self._track_path(robot, track_id) + "/category",
                          self._with_epoch(body, epoch))

    def recognize_track(self, robot: str, track_id: int, *,
                        epoch: Optional[str] = None) -> Json:
        """ask-category by TrackID. Answers as :meth:`recognize`."""
        return self._call("POST",
                          self._track_path(robot, track_id) + "/recognize",
                          self._with_epoch({}, epoch))

    def teach_track_affordance(self, robot: str, track_id: int,
                               affordance: str, *,
                               epoch: Optional[str] = None) -> Json:
        """teach-affordance by TrackID. Answers as
        :meth:`teach_affordance`."""
        return self._call("POST",
                          self._track_path(robot, track_id) + "/affordance",
                          self._with_epoch({"affordance": affordance}, epoch))

    def teach_track_grasp(self, robot: str, track_id: int, pose: PoseLike,
                          affordance: str, *,
                          epoch: Optional[str] = None) -> Json:
        """teach-grasp by TrackID: ``pose`` (X_WG in the frame of the robot's
        scene cloud, approaching along +z; kinesthetic teaching) grasps the
        track's object. Answers as :meth:`teach_grasp`."""
        body: Json = {"pose": as_pose(pose).to_json(), "affordance": affordance}
        return self._call("POST",
                          self._track_path(robot, track_id) + "/grasps",
                          self._with_epoch(body, epoch))

    def plan_track_grasp(
        self,
        robot: str,
        track_id: int,
        *,
        affordance: Optional[str] = None,
        base: Optional[Sequence[float]] = None,
        max_reach: Optional[float] = None,
        box_min: Optional[Sequence[float]] = None,
        box_max: Optional[Sequence[float]] = None,
        epoch: Optional[str] = None,
    ) -> Json:
        """grasp by TrackID: plans for the track's latest view, in the frame
        of the robot's scene cloud. Arguments and answer as
        :meth:`plan_grasp`."""
        body: Json = self._with_epoch({}, epoch)
        if affordance is not None:
            body["affordance"] = affordance
        workspace = self._workspace(base, max_reach, box_min, box_max)
        if workspace:
            body["workspace"] = workspace
        return self._call("POST",
                          self._track_path(robot, track_id) + "/grasps/plan",
                          body)

    # ---- the whole knowledge base ----

    def export(self) -> Json:
        """``GET /v1/export``: the whole knowledge base (raw views included)
        as one bundle, for :meth:`import_bundle` on another server."""
        return self._call("GET", "/v1/export")

    def import_bundle(self, bundle: Mapping[str, Any]) -> Json:
        """``POST /v1/import``: adds a bundle's views, affordance instances
        and grasp templates (all or nothing). Returns what was added:
        ``{"views", "new_categories", "affordance_instances",
        "grasp_templates"}``."""
        return self._call("POST", "/v1/import", dict(bundle))

    def import_views(self, views: Iterable[Tuple[str, CloudLike]], *,
                     frame: str = "world",
                     batch_bytes: int = 8 << 20) -> Json:
        """Batch import of labelled views (prior knowledge).

        Sends ``(category, cloud)`` pairs as import bundles of at most about
        ``batch_bytes`` of JSON each (below the server's body limit); each
        bundle is all or nothing, the whole call is not. Returns the summed
        counts of :meth:`import_bundle` plus ``"requests"``.
        """
        total: Json = {"views": 0, "new_categories": 0,
                       "affordance_instances": 0, "grasp_templates": 0,
                       "requests": 0}
        batch: List[Json] = []
        size = 0

        def flush() -> None:
            nonlocal batch, size
            if not batch:
                return
            out = self.import_bundle({"format": "engram-knowledge",
                                      "version": 1, "views": batch})
            for key in ("views", "new_categories", "affordance_instances",
                        "grasp_templates"):
                total[key] += int(out.get(key, 0))
            total["requests"] += 1
            batch, size = [], 0

        for category, cloud in views:
            item = {"category": category, "cloud": self._cloud(cloud, frame)}
            item_size = len(json.dumps(item, separators=(",", ":")))
            if batch and size + item_size > batch_bytes:
                flush()
            batch.append(item)
            size += item_size
        flush()
        return total

    # ---- tokens (admin) ----

    def tokens(self) -> Json:
        """``GET /v1/tokens``: ``{"tokens": [{"name", "role", "created_at",
        "created_by"}]}`` (never the secrets)."""
        return self._call("GET", "/v1/tokens")

    def create_token(self, name: str, role: str) -> Json:
        """``POST /v1/tokens``: issues a token of ``role`` (admin, teacher,
        robot, reader). Returns ``{"name", "role", "token"}``; the secret is
        shown only here."""
        return self._call("POST", "/v1/tokens", {"name": name, "role": role})

    def delete_token(self, name: str) -> Json:
        """``DELETE /v1/tokens/{name}``: revokes a token at once."""
        return self._call("DELETE", "/v1/tokens/" + _segment(name, "name"))

    # ---- plumbing ----

    def request(self, method: str, path: str,
                body: Optional[Mapping[str, Any]] = None) -> Any:
        """Sends any request to the API and returns the decoded JSON answer
        (for routes newer than this client). Raises EngramError like every
        method."""
        if not path.startswith("/"):
            raise ValueError("path: must start with '/'")
        return self._call(method, path, None if body is None else dict(body))

    @staticmethod
    def _workspace(base: Optional[Sequence[float]],
                   max_reach: Optional[float],
                   box_min: Optional[Sequence[float]],
                   box_max: Optional[Sequence[float]]) -> Json:
        workspace: Json = {}
        if (base is None) != (max_reach is None):
            raise ValueError("base and max_reach: give both or neither")
        if base is not None:
            workspace["base"] = list(vector(base, "base"))
            workspace["max_reach"] = float(max_reach)  # type: ignore[arg-type]
        if (box_min is None) != (box_max is None):
            raise ValueError("box_min and box_max: give both or neither")
        if box_min is not None:
            workspace["box"] = {"min": list(vector(box_min, "box_min")),
                                "max": list(vector(box_max, "box_max"))}
        return workspace

    @staticmethod
    def _with_epoch(body: Json, epoch: Optional[str]) -> Json:
        if epoch is not None:
            body["epoch"] = str(epoch)
        return body

    @staticmethod
    def _robot_path(robot: str) -> str:
        return "/v1/robots/" + _segment(robot, "robot")

    @classmethod
    def _track_path(cls, robot: str, track_id: int) -> str:
        if isinstance(track_id, bool) or not isinstance(track_id, int) or \
                track_id < 0:
            raise ValueError("track_id: must be an integer >= 0")
        return cls._robot_path(robot) + f"/objects/{track_id}"

    def _cloud(self, cloud: CloudLike, frame: str) -> Json:
        return as_cloud(cloud, frame, self.encoding).to_json()

    def _teach_view(self, category: str, cloud: CloudLike, frame: str,
                    correction: bool) -> Json:
        body: Json = {"cloud": self._cloud(cloud, frame)}
        if correction:
            body["correction"] = True
        return self._call(
            "POST", "/v1/categories/" + _segment(category, "category") +
            "/views", body)

    def _call(self, method: str, path: str, body: Optional[Json] = None,
              text: bool = False, allow_empty: bool = False) -> Any:
        data = None
        headers = {"Accept": "application/json",
                   "User-Agent": "engram-python-client"}
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        if body is not None:
            data = json.dumps(body, separators=(",", ":"),
                              allow_nan=False).encode("utf-8")
            headers["Content-Type"] = "application/json"
        after = max(self.read_after,
                    self.last_change if self.read_your_writes else 0)
        if after > 0:
            headers["X-Engram-After-Change"] = str(after)
        attempt = 0
        while True:
            status, reason, answer_headers, payload = self._exchange(
                method, path, data, headers)
            if status != 503 or attempt >= self.retries:
                break
            time.sleep(self._retry_delay(attempt,
                                         answer_headers.get("retry-after")))
            attempt += 1
        change = answer_headers.get("x-engram-change")
        if change is not None and change.isdigit():
            self.last_change = max(self.last_change, int(change))
        if 200 <= status < 300:
            if allow_empty and status == 204:
                return None
            if text:
                return payload.decode("utf-8", "replace")
            try:
                return json.loads(payload.decode("utf-8"))
            except ValueError as e:
                raise EngramError(
                    "DATA_LOSS",
                    f"the answer to {method} {path} is not JSON: {e}", status,
                    method, path) from None
        raise self._error(status, reason, payload, method, path)

    def _retry_delay(self, attempt: int, retry_after: Optional[str]) -> float:
        delay = self.retry_backoff * (2 ** attempt)
        if retry_after is not None:
            try:
                delay = float(retry_after)
            except ValueError:
                pass
        return max(0.0, min(delay, self.max_retry_delay))

    @staticmethod
    def _error(status: int, reason: str, payload: bytes, method: str,
               path: str) -> EngramError:
        try:
            error = json.loads(payload.decode("utf-8"))["error"]
            code, message = error["code"], error.get("message", "")
            if isinstance(code, str) and isinstance(message, str) and code:
                return EngramError(code, message, status, method, path)
        except (ValueError, KeyError, TypeError):
            pass
        start = payload[:200].decode("utf-8", "replace")
        return EngramError(code_for_http_status(status),
                           f"HTTP {status} {reason}: {start}".rstrip(": "),
                           status, method, path)

    def _open(self) -> http.client.HTTPConnection:
        # The server closes idle keep-alive connections after a few seconds;
        # one idle for longer than this is reopened instead of reused.
        if (self._conn is not None and self._requests_on_conn > 0 and
                time.monotonic() - self._last_used > 1.0):
            self.close()
        if self._conn is None:
            cls = (http.client.HTTPSConnection
                   if self._https else http.client.HTTPConnection)
            self._conn = cls(self._host, self._port, timeout=self.timeout)
            self._requests_on_conn = 0
        if self._conn.sock is None:
            self._conn.connect()
            self._conn.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY,
                                       1)
            self._requests_on_conn = 0
        return self._conn

    def _exchange(self, method: str, path: str, data: Optional[bytes],
                  headers: Dict[str, str]
                  ) -> Tuple[int, str, Dict[str, str], bytes]:
        where = f"engramd at {self._host}:{self._port}"
        for fresh in (False, True):
            try:
                conn = self._open()
            except socket.timeout:
                self.close()
                raise EngramError(
                    "DEADLINE_EXCEEDED",
                    f"{where}: no connection within {self.timeout:g} s",
                    None, method, path) from None
            except OSError as e:
                self.close()
                raise EngramError("UNAVAILABLE",
                                  f"{where}: cannot connect: {e}", None,
                                  method, path) from None
            reused = self._requests_on_conn > 0
            try:
                try:
                    conn.request(method, self._prefix + path, body=data,
                                 headers=headers)
                except (BrokenPipeError, ConnectionResetError):
                    # The server may answer (413: body too large) and close
                    # before reading the whole body: read what it said.
                    pass
                response = conn.getresponse()
                payload = response.read()
            except socket.timeout:
                self.close()
                raise EngramError(
                    "DEADLINE_EXCEEDED",
                    f"{where} did not answer {method} {path} within "
                    f"{self.timeout:g} s", None, method, path) from None
            except (http.client.RemoteDisconnected, ConnectionError,
                    http.client.BadStatusLine) as e:
                self.close()
                if reused and not fresh:
                    continue  # a stale keep-alive connection: once, anew
                raise EngramError(
                    "UNAVAILABLE",
                    f"{where} closed the connection during {method} {path}: "
                    f"{e}", None, method, path) from None
            except (OSError, http.client.HTTPException) as e:
                self.close()
                raise EngramError(
                    "UNAVAILABLE",
                    f"{where}: {method} {path} failed: {e}", None, method,
                    path) from None
            self._requests_on_conn += 1
            self._last_used = time.monotonic()
            if response.will_close:
                self.close()
            answer_headers = {k.lower(): v for k, v in response.getheaders()}
            return response.status, response.reason, answer_headers, payload
        raise AssertionError("unreachable")
