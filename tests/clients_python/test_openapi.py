"""docs/openapi.yaml holds to the server: the request bodies the Python
client sends and the answers of a live engramd validate against the schemas
the spec names for their path, method and status, and statically every
operation has a unique operationId, every tag used is declared, and every
status the route table's rows can answer is listed.

The spec is OpenAPI 3.0: its schemas become JSON Schema (draft 7) by
turning `nullable: true` into a null alternative and the boolean
`exclusiveMinimum` into the number form; `$ref`s resolve against the whole
converted document. A disagreement fails naming the method, the path
template, the status and the JSON pointer of the offending value.

Needs PyYAML and jsonschema (Debian python3-yaml, python3-jsonschema;
scripts/install_deps.sh); without them the module is skipped.
"""

from __future__ import annotations

import copy
import json
import os
import random
import re
import unittest
import warnings
from typing import Any, Dict, List, Optional, Tuple

from engramd_testing import (ADMIN, READER, ROBOT, SIDE_GRASP, SOURCE_DIR,
                             TEACHER, Engramd, box, grasp_block, moved, view)

from engram_client import Client, EngramError

try:
    import jsonschema
    import yaml
    MISSING = None
except ImportError as e:  # pragma: no cover - depends on the machine
    MISSING = f"{e.name} is not installed (scripts/install_deps.sh)"

# ENGRAM_OPENAPI checks another copy of the spec (a draft) instead.
SPEC_PATH = os.environ.get("ENGRAM_OPENAPI") or os.path.join(
    SOURCE_DIR, "docs", "openapi.yaml")
ROUTES_PATH = os.path.join(SOURCE_DIR, "api", "routes.cc")
METHODS = ("get", "post", "put", "patch", "delete", "options")


def load_spec() -> Dict[str, Any]:
    with open(SPEC_PATH) as f:
        return yaml.safe_load(f)


def to_json_schema(node: Any, closed: bool = False) -> Any:
    """An OpenAPI 3.0 document with every schema in JSON Schema draft 7
    form: `nullable` becomes a null alternative, a boolean
    `exclusiveMinimum`/`exclusiveMaximum` the number form. With `closed`,
    an object schema that lists properties and says nothing of others
    admits no others: an answer's field the spec does not name is a
    disagreement."""
    if isinstance(node, list):
        return [to_json_schema(v, closed) for v in node]
    if not isinstance(node, dict):
        return node
    out = {k: (to_json_schema(v, closed) if k != "properties" else
               {name: to_json_schema(p, closed) for name, p in v.items()})
           for k, v in node.items()}
    if closed and isinstance(out.get("properties"), dict) and \
            "additionalProperties" not in out:
        out["additionalProperties"] = False
    for bound, limit in (("exclusiveMinimum", "minimum"),
                         ("exclusiveMaximum", "maximum")):
        if isinstance(out.get(bound), bool):
            if out[bound] and limit in out:
                out[bound] = out.pop(limit)
            else:
                del out[bound]
    if out.pop("nullable", False) is True:
        if isinstance(out.get("type"), str):
            out["type"] = [out["type"], "null"]
            if "enum" in out:
                out["enum"] = list(out["enum"]) + [None]
        else:
            rest = {k: v for k, v in out.items() if k != "description"}
            out = {"anyOf": [rest, {"type": "null"}]}
            if "description" in node:
                out["description"] = node["description"]
    return out


def pointer(parts) -> str:
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1")
                   for p in parts) or "/"


def template_pattern(template: str) -> "re.Pattern[str]":
    """The server's matcher for a path template (api/routes.cc)."""
    def param(m: "re.Match[str]") -> str:
        name = m.group(1)
        if name == "track_id":
            return "[0-9]{1,18}"
        if name == "file":
            return "[A-Za-z0-9_.-]{1,128}"
        if name == "robot":
            return "[^/]+"
        return ".+"
    return re.compile(re.sub(r"\\\{(\w+)\\\}", param, re.escape(template)) +
                      "$")


def literal_characters(template: str) -> int:
    return len(re.sub(r"\{\w+\}", "", template))


def route_rows() -> List[Tuple[str, str, str, str, int]]:
    """The rows of api/routes.cc: (id, method, path, access, status)."""
    with open(ROUTES_PATH) as f:
        text = f.read()
    rows = re.findall(
        r'\{R::(\w+),\s*"(\w+)",\s*"([^"]*)",\s*A::(\w+),\s*"[^"]*",\s*'
        r'"[^"]*",\s*(\d+)\}', text)
    return [(i, m, p, a, int(s)) for i, m, p, a, s in rows]


# The statuses that a route's own handler answers, beyond the ones every
# row gets from the boundary (server/http_server.cc, Handle): 400 for a
# body on a GET or a bad X-Engram-After-Change, 500 for an internal error,
# 503 for a busy store or a change not yet applied; with a token, 401 and
# 403 (a role that may not, or no token and a non-loopback Host); with a
# body, 413. Keyed by the RouteId of api/routes.h.
HANDLER_STATUSES = {
    "kReady": {503},
    "kGetCategory": {404},
    "kDeleteCategory": {404},
    "kCategoryViews": {404},
    "kDeleteToken": {404},
    "kAudit": {501},
    "kConsoleIndex": {404},
    "kConsoleAsset": {404},
    "kGetRobot": {404},
    "kListObjects": {404},
    "kGetObject": {404, 409},
    "kLatestScene": {204, 404},
    "kTrackCategory": {404, 409},
    "kTrackRecognize": {404, 409},
    "kTrackAffordance": {404, 409},
    "kTrackPlanGrasp": {404, 409},
    "kTrackGrasp": {404, 409},
}


def required_statuses(row) -> set:
    rid, method, _, access, status = row
    out = {status, 400, 500, 503}
    if access != "kPublic":
        out |= {401, 403}
    if method in ("POST", "PUT", "PATCH"):
        out.add(413)
    return out | HANDLER_STATUSES.get(rid, set())


class SpecChecker:
    """Validates exchanges against the spec and collects disagreements."""

    def __init__(self, spec: Dict[str, Any]) -> None:
        self.spec = spec
        self.doc = to_json_schema(spec)
        # Answers are held to the closed form: every field documented.
        self.closed = to_json_schema(spec, closed=True)
        with warnings.catch_warnings():
            # RefResolver is deprecated from jsonschema 4.18 on; Debian 12
            # ships 4.10, which has nothing else.
            warnings.simplefilter("ignore", DeprecationWarning)
            self.resolver = jsonschema.RefResolver("", self.doc)
            self.closed_resolver = jsonschema.RefResolver("", self.closed)
        self.templates = sorted(spec["paths"], key=literal_characters,
                                reverse=True)
        self.problems: List[str] = []
        self.seen: set = set()

    def resolve(self, node: Dict[str, Any]) -> Dict[str, Any]:
        while isinstance(node, dict) and "$ref" in node:
            _, node = self.resolver.resolve(node["$ref"])
        return node

    def template(self, method: str, path: str) -> Optional[str]:
        path = path.split("?", 1)[0]
        for t in self.templates:
            if method.lower() in self.doc["paths"][t] and \
                    template_pattern(t).match(path):
                return t
        return None

    def validate(self, where: str, schema: Dict[str, Any], value: Any,
                 what: str) -> None:
        resolver = self.closed_resolver if what == "answer" else self.resolver
        validator = jsonschema.Draft7Validator(schema, resolver=resolver)
        for e in sorted(validator.iter_errors(value), key=lambda e: list(
                e.absolute_path)):
            self.problems.append(
                f"{where}: {what} {pointer(e.absolute_path)}: {e.message} "
                f"(schema {pointer(e.absolute_schema_path)})"[:600])

    def check(self, method: str, path: str, body: Optional[bytes],
              status: int, content_type: str, payload: bytes) -> None:
        t = self.template(method, path)
        if t is None:
            # A path no route takes: 404 with the error body.
            if status == 404:
                self.validate(f"{method} {path} 404",
                              {"$ref": "#/components/schemas/Error"},
                              json.loads(payload), "answer")
            else:
                self.problems.append(f"{method} {path}: no path of the spec")
            return
        op = self.doc["paths"][t][method.lower()]
        where = f"{method} {t} {status}"
        self.seen.add((method, t, status))
        # A request refused on purpose (4xx) need not be valid.
        if body and 200 <= status < 300:
            request = self.resolve(op.get("requestBody", {}))
            schema = request.get("content", {}).get(
                "application/json", {}).get("schema")
            if schema is None:
                self.problems.append(f"{where}: a body, but no requestBody")
            else:
                self.validate(where, schema, json.loads(body), "request")
        responses = op.get("responses", {})
        response = responses.get(str(status))
        if response is None:
            self.problems.append(f"{where}: status not in the responses")
            return
        response = self.resolve(response)
        op = self.closed["paths"][t][method.lower()]
        response = op["responses"][str(status)]
        while "$ref" in response:
            _, response = self.closed_resolver.resolve(response["$ref"])
        content = response.get("content", {})
        if "application/json" not in content_type or not payload:
            return
        if "application/json" not in content:
            self.problems.append(f"{where}: a JSON answer, none documented")
            return
        self.validate(where, content["application/json"].get("schema", {}),
                      json.loads(payload), "answer")


class RecordingClient(Client):
    """The Python client, every exchange checked against the spec."""

    def __init__(self, url: str, token: Optional[str], checker: SpecChecker,
                 **kwargs: Any) -> None:
        super().__init__(url, token, timeout=600, **kwargs)
        self.checker = checker

    def _exchange(self, method, path, data, headers):
        out = super()._exchange(method, path, data, headers)
        status, _, answer_headers, payload = out
        self.checker.check(method, path, data, status,
                           answer_headers.get("content-type", ""), payload)
        return out


def table_scene(seed: int) -> List[List[float]]:
    """A 1 m table at z = 0 with a box and a smaller box standing on it."""
    rng = random.Random(seed)
    pts = [[-.5 + i * .01 + rng.uniform(-.002, .002),
            -.5 + j * .01 + rng.uniform(-.002, .002),
            rng.uniform(-.001, .001)] for i in range(100) for j in range(100)]
    pts += moved(box(.16, .06, .22, 1500, rng), .3, [-.2, -.1, .001])
    pts += moved(box(.08, .08, .12, 1000, rng), 1., [.2, .15, .001])
    return pts


@unittest.skipIf(MISSING, MISSING)
class StaticSpecTest(unittest.TestCase):
    """What the spec says without a server."""

    @classmethod
    def setUpClass(cls):
        cls.spec = load_spec()

    def operations(self):
        for path, item in self.spec["paths"].items():
            for method in METHODS:
                if method in item:
                    yield path, method.upper(), item[method]

    def test_every_operation_has_a_unique_lower_camel_operation_id(self):
        seen = {}
        for path, method, op in self.operations():
            oid = op.get("operationId")
            if oid is None:
                self.fail(f"{method} {path}: no operationId")
            self.assertRegex(oid, r"^[a-z][A-Za-z0-9]*$", f"{method} {path}")
            self.assertNotIn(oid, seen, f"{method} {path}: operationId "
                             f"{oid} also on {seen.get(oid)}")
            seen[oid] = f"{method} {path}"

    def test_every_tag_used_is_declared(self):
        declared = {t["name"] for t in self.spec.get("tags", [])}
        for path, method, op in self.operations():
            for tag in op.get("tags", []):
                self.assertIn(tag, declared, f"{method} {path}: tag {tag} "
                              "is not declared under tags:")

    def test_every_status_the_route_table_can_answer_is_listed(self):
        rows = route_rows()
        self.assertGreaterEqual(len(rows), 30, "api/routes.cc not read")
        missing = []
        for row in rows:
            _, method, path, _, _ = row
            op = self.spec["paths"].get(path, {}).get(method.lower())
            if op is None:
                missing.append(f"{method} {path}: not in the spec")
                continue
            listed = {int(s) for s in op.get("responses", {})}
            for s in sorted(required_statuses(row) - listed):
                missing.append(f"{method} {path} {s}: not in the responses")
        self.assertEqual(missing, [], "\n".join(missing))

    def test_every_ref_resolves_and_every_schema_is_valid(self):
        checker = SpecChecker(self.spec)
        problems = []

        def walk(node, at):
            if isinstance(node, dict):
                if "$ref" in node:
                    try:
                        checker.resolver.resolve(node["$ref"])
                    except jsonschema.RefResolutionError as e:
                        problems.append(f"{pointer(at)}: {e}")
                for k, v in node.items():
                    walk(v, at + [k])
            elif isinstance(node, list):
                for i, v in enumerate(node):
                    walk(v, at + [i])
        walk(checker.doc, [])
        for name, schema in checker.doc["components"]["schemas"].items():
            try:
                jsonschema.Draft7Validator.check_schema(schema)
            except jsonschema.SchemaError as e:
                problems.append(f"/components/schemas/{name}: {e.message}")
        self.assertEqual(problems, [], "\n".join(problems))


@unittest.skipIf(MISSING, MISSING)
class LiveSpecTest(unittest.TestCase):
    """Real requests and answers of a live engramd against the spec."""

    @classmethod
    def setUpClass(cls):
        cls.checker = SpecChecker(load_spec())
        cls.server = Engramd().start()
        url = cls.server.url
        cls.admin = RecordingClient(url, ADMIN, cls.checker)
        cls.teacher = RecordingClient(url, TEACHER, cls.checker)
        cls.robot = RecordingClient(url, ROBOT, cls.checker)
        cls.reader = RecordingClient(url, READER, cls.checker)
        cls.anonymous = RecordingClient(url, None, cls.checker)

    @classmethod
    def tearDownClass(cls):
        for c in (cls.admin, cls.teacher, cls.robot, cls.reader,
                  cls.anonymous):
            c.close()
        cls.server.__exit__()

    def setUp(self):
        del self.checker.problems[:]

    def assertAgrees(self):
        problems = list(self.checker.problems)
        self.assertEqual(problems, [], "the spec disagrees with engramd:\n" +
                         "\n".join(problems))

    def expect_error(self, status, call, *args, **kwargs):
        with self.assertRaises(EngramError) as ctx:
            call(*args, **kwargs)
        self.assertEqual(ctx.exception.http_status, status, ctx.exception)

    def test_service_and_administration(self):
        self.anonymous.health()
        self.anonymous.request("GET", "/readyz")
        self.reader.info()
        self.reader.request("GET", "/v1/whoami")
        self.admin.create_token("spec_robot", "robot")
        self.admin.request("POST", "/v1/tokens", {
            "name": "spec_bound", "role": "robot", "robots": ["spec_bot"]})
        self.admin.tokens()
        self.admin.delete_token("spec_robot")
        self.teacher.teach("spec_audit", view("box", 1))
        self.teacher.request("GET", "/v1/audit?limit=2")
        self.assertAgrees()

    def test_knowledge(self):
        for seed in range(3):
            self.teacher.teach("spec_box", view("box", seed))
            self.teacher.teach("spec_can", view("can", seed),
                               frame="camera")
        self.teacher.correct("spec_can", view("can", 9))
        self.reader.recognize(view("box", 11))
        self.reader.recognize(view("can", 12), top=2, table_normal=[0, 0, 1])
        self.reader.categories()
        self.reader.category("spec_box")
        self.reader.request("GET", "/v1/categories/spec_box/views?limit=2&"
                            "points=50")
        self.teacher.teach_affordance("spec_side", grasp_block(1))
        self.reader.affordances()
        position, orientation = SIDE_GRASP
        self.teacher.teach_grasp("spec_side", grasp_block(2),
                                 {"position": list(position),
                                  "orientation": list(orientation)})
        self.reader.grasps()
        self.robot.plan_grasp(grasp_block(3))
        self.robot.plan_grasp(grasp_block(4), affordance="spec_side",
                              base=[0, 0, 0], max_reach=2.0)
        bundle = self.teacher.export()
        self.teacher.import_bundle({"format": "engram-knowledge",
                                    "version": 1,
                                    "views": bundle["views"][:1]})
        self.admin.delete_category("spec_can")
        self.assertAgrees()

    def test_an_empty_knowledge_base_answers_too(self):
        with Engramd() as empty:
            c = RecordingClient(empty.url, READER, self.checker)
            try:
                c.recognize(view("box", 1))
                c.categories()
                c.affordances()
                c.grasps()
                RecordingClient(empty.url, ROBOT, self.checker).plan_grasp(
                    grasp_block(1))
            finally:
                c.close()
        self.assertAgrees()

    def test_scenes_and_actions_by_track_id(self):
        normal = [0, 0, 1]
        out = self.robot.post_scene("spec_bot", table_scene(1),
                                    table_normal=normal, viewpoint=[0, 0, 1.5])
        self.assertGreaterEqual(len(out["objects"]), 2, out)
        # An organized cloud (width x height points) with its indices.
        pts = table_scene(2)
        pts = pts[:len(pts) // 100 * 100]
        self.robot.post_scene("spec_organized", pts, 100, len(pts) // 100,
                              table_normal=normal, viewpoint=[0, 0, 1.5],
                              include_indices=True)
        # No table in the scene: 200 with no table and no objects, which
        # the spec must not give as an error status.
        none = self.robot.post_scene("spec_bot", [[0, 0, 0], [0, 1, 0],
                                                  [1, 0, 0], [.3, .3, .4]])
        self.assertIsNone(none["table"])
        self.assertEqual(none["objects"], [])
        post = self.checker.spec["paths"]["/v1/robots/{robot}/scenes"]["post"]
        for status, response in post["responses"].items():
            if not status.startswith("2"):
                self.assertNotIn("no table", json.dumps(response),
                                 f"POST /v1/robots/{{robot}}/scenes {status}:"
                                 " engramd answers no table with 200")
        out = self.robot.post_scene("spec_bot", table_scene(1),
                                    table_normal=normal, viewpoint=[0, 0, 1.5])
        a, b = sorted(o["track_id"] for o in out["objects"])[:2]
        epoch = out["epoch"]
        self.reader.robots()
        self.reader.request("GET", "/v1/robots/spec_bot")
        self.reader.objects("spec_bot")
        self.reader.object("spec_bot", a, epoch=epoch)
        self.reader.latest_scene("spec_bot")
        self.reader.latest_scene("spec_bot", after=out["frame"])
        self.teacher.teach_track("spec_bot", a, "spec_scene_a", epoch=epoch)
        self.teacher.teach_track("spec_bot", b, "spec_scene_b")
        self.teacher.teach_track("spec_bot", b, "spec_scene_a",
                                 correction=True)
        self.reader.recognize_track("spec_bot", a, epoch=epoch)
        self.teacher.teach_track_affordance("spec_bot", a, "spec_top")
        obj = next(o for o in out["objects"] if o["track_id"] == a)
        c = obj["box"]["center"]
        top = c[2] + obj["box"]["dimensions"][2] / 2 + .06
        self.teacher.teach_track_grasp(
            "spec_bot", a, {"position": [c[0], c[1], top],
                            "orientation": [1, 0, 0, 0]}, "spec_top")
        self.robot.plan_track_grasp("spec_bot", a)
        self.robot.plan_track_grasp("spec_bot", b, affordance="spec_top",
                                    base=[50, 50, 50], max_reach=.1)
        self.assertAgrees()

    def test_errors(self):
        self.expect_error(400, self.reader.recognize, [[0, 0, 0]] * 2)
        self.expect_error(400, self.teacher.request, "POST",
                          "/v1/categories/spec_err/views",
                          {"cloud": {"points": [[0, 0, 0]] * 5},
                           "colour": "red"})
        self.expect_error(401, self.anonymous.info)
        self.expect_error(401, RecordingClient(self.server.url, "wrong-secret",
                                               self.checker).categories)
        self.expect_error(403, self.reader.teach, "spec_err", view("box", 1))
        self.expect_error(403, self.robot.tokens)
        self.expect_error(404, self.reader.category, "spec_no_such")
        self.expect_error(404, self.admin.delete_token, "spec_no_such")
        self.expect_error(404, self.reader.objects, "spec_no_bot")
        self.expect_error(404, self.reader.request, "GET", "/v1/no_such")
        out = self.robot.post_scene("spec_err_bot", table_scene(3),
                                    table_normal=[0, 0, 1],
                                    viewpoint=[0, 0, 1.5])
        track = out["objects"][0]["track_id"]
        stale = "000000000000000000000000.1"
        self.expect_error(409, self.reader.object, "spec_err_bot", track,
                          epoch=stale)
        self.expect_error(409, self.teacher.teach_track, "spec_err_bot",
                          track, "spec_err", epoch=stale)
        self.expect_error(404, self.reader.object, "spec_err_bot", 999)
        self.assertAgrees()


if __name__ == "__main__":
    unittest.main()
