"""engram_client.Client against a live engramd: every method, every cloud
input, and the mapping of the server's errors (401, 403, 404, 413, 400 with
the field named) and of connection failures onto EngramError."""

from __future__ import annotations

import array
import http.server
import os
import socket
import tempfile
import threading
import time
import unittest

from engramd_testing import (ADMIN, READER, ROBOT, SIDE_GRASP, TEACHER,
                             Engramd, grasp_block, moved, view,
                             write_ascii_pcd)
from live_server import LiveServerTest

from engram_client import Client, Cloud, EngramError, Pose, as_cloud

try:
    import numpy
except ImportError:  # NumPy is optional
    numpy = None


def float32_rows(points):
    """The rows rounded to float32, as the server will see them."""
    flat = array.array("f", (v for p in points for v in p))
    return [list(flat[i:i + 3]) for i in range(0, len(flat), 3)]


class ServerAndCategoryTest(LiveServerTest):
    def test_health_info_metrics(self):
        self.assertEqual(Client(self.url).health(), {"status": "ok"})
        info = self.teacher.info()
        self.assertEqual(info["name"], "engramd")
        self.assertEqual(info["principal"], {"name": "tom", "role": "teacher"})
        self.assertEqual(info["parameters"]["good"]["bins"], 15)
        self.assertIn("max_body_bytes", info["limits"])
        self.teacher.teach("metric_probe", view("box", 900))
        text = self.teacher.metrics()
        self.assertIsInstance(text, str)
        self.assertRegex(text, r"engram_knowledge_views \d+")

    def test_teach_recognize_correct_list_get_delete(self):
        for i in range(3):
            r = self.teacher.teach("crate", view("box", 10 + i))
            self.assertEqual(r["category"], "crate")
            self.assertEqual(r["created_category"], i == 0)
            self.assertFalse(r["correction"])
            self.assertEqual(r["category_views"], i + 1)
            self.teacher.teach("tin", view("can", 20 + i))
        answer = self.robot.recognize(view("box", 99), top=2,
                                      table_normal=(0, 0, 1), frame="camera")
        self.assertEqual(answer["category"], "crate")
        self.assertEqual(answer["frame"], "camera")
        self.assertLessEqual(len(answer["scores"]), 2)
        self.assertEqual(answer["scores"][0]["category"], "crate")
        self.assertGreater(answer["scores"][0]["posterior"], 0.5)
        self.assertEqual(answer["object"]["points"], 600)

        fixed = self.teacher.correct("tin", view("can", 98))
        self.assertTrue(fixed["correction"])
        self.assertEqual(fixed["category_views"], 4)
        listed = {c["name"]: c for c in self.robot.categories()["categories"]}
        self.assertEqual(listed["crate"]["views"], 3)
        self.assertEqual(listed["tin"]["corrections"], 1)
        detail = self.robot.category("tin")
        self.assertEqual(detail["views"], 4)
        self.assertEqual(detail["corrections"], 1)
        self.assertEqual(len(detail["view_list"]), 4)
        self.assertEqual([v["taught_by"] for v in detail["view_list"]],
                         ["tom"] * 4)
        self.assertEqual(
            sum(1 for v in detail["view_list"] if v["correction"]), 1)

        self.assertEngramError("PERMISSION_DENIED", 403,
                               self.teacher.delete_category, "crate")
        gone = self.admin.delete_category("crate")
        self.assertEqual(gone, {"deleted": "crate", "views_removed": 3})
        e = self.assertEngramError("NOT_FOUND", 404, self.robot.category,
                                   "crate")
        self.assertIn("crate", e.message)

    def test_every_cloud_input_reaches_the_server_as_the_same_points(self):
        points = float32_rows(view("box", 31))
        for i in range(3):
            self.teacher.teach("carton", view("box", 40 + i))
            self.teacher.teach("tube", view("can", 50 + i))
        flat = array.array("f", (v for p in points for v in p))
        with tempfile.TemporaryDirectory() as tmp:
            pcd = os.path.join(tmp, "view.pcd")
            write_ascii_pcd(pcd, points)
            inputs = {
                "rows": points,
                "tuples": [tuple(p) for p in points],
                "array": flat,
                "array_d": array.array("d", flat),
                "bytes": flat.tobytes(),
                "bytearray": bytearray(flat.tobytes()),
                "memoryview": memoryview(flat.tobytes()),
                "pcd_path": pcd,
                "pcd_cloud": Cloud.from_pcd(pcd),
                "cloud": Cloud.from_points(points),
            }
            if numpy is not None:
                inputs["numpy64"] = numpy.array(points)
                inputs["numpy32"] = numpy.array(points, dtype=numpy.float32)
            answers = {name: self.robot.recognize(value)
                       for name, value in inputs.items()}
        reference = answers["rows"]
        self.assertEqual(reference["category"], "carton")
        for name, answer in answers.items():
            self.assertEqual(answer["scores"], reference["scores"], name)
            self.assertEqual(answer["object"], reference["object"], name)
        # JSON numbers (full double precision) give the same category.
        exact = Client(self.url, ROBOT, encoding="points")
        self.assertEqual(exact.recognize(points)["category"], "carton")
        exact.close()

    @unittest.skipIf(numpy is None, "NumPy is not installed (optional)")
    def test_numpy_with_colour(self):
        rgb = numpy.array([[200, 10, 10]] * 600)
        coloured = numpy.hstack([numpy.array(view("box", 61)), rgb])
        cloud = as_cloud(coloured)
        self.assertEqual(cloud.encoding, "xyzrgb32")
        self.assertEqual(self.teacher.teach("red_box", cloud)["category"],
                         "red_box")

    def test_coloured_rows_and_json_points(self):
        rows = [p + [255, 128, 0] for p in view("box", 71)]
        self.assertEqual(Cloud.from_points(rows).encoding, "xyzrgb32")
        self.teacher.teach("orange_box", rows)
        colors = [(0, 0, 255)] * 600
        as_json = Cloud.from_points(view("box", 72), colors=colors,
                                    encoding="points")
        self.assertEqual(as_json.to_json()["points"][0][3:], [0, 0, 255])
        self.assertEqual(
            self.teacher.teach("orange_box", as_json)["category_views"], 2)


class ReadYourWritesTest(LiveServerTest):
    def test_writes_name_their_change_and_reads_can_wait_for_one(self):
        teacher = Client(self.url, TEACHER, timeout=600,
                         read_your_writes=True)
        self.addCleanup(teacher.close)
        before = teacher.last_change
        teacher.teach("ryw_box", view("box", 61))
        first = teacher.last_change
        self.assertGreater(first, before)
        teacher.teach("ryw_box", view("box", 62))
        self.assertGreater(teacher.last_change, first)
        # Its next read waits for its own writes: here, already applied.
        self.assertEqual(teacher.category("ryw_box")["views"], 2)
        # A change no one has made yet: 503 once the wait is over, with how
        # far the server is.
        ahead = Client(self.url, READER, timeout=600, retries=0)
        self.addCleanup(ahead.close)
        ahead.read_after = teacher.last_change + 1000
        e = self.assertEngramError("UNAVAILABLE", 503, ahead.categories)
        self.assertIn("has applied changes up to", str(e))


class AffordanceAndGraspTest(LiveServerTest):
    def test_teach_affordance_grasp_and_plan(self):
        block = grasp_block()
        taught = self.teacher.teach_affordance("side_grasp", block,
                                               table_normal=[0, 0, 1])
        self.assertEqual(taught["affordance"], "side_grasp")
        self.assertEqual(taught["affordance_instances"], 1)
        listed = self.robot.affordances()["affordances"]
        self.assertEqual([a["name"] for a in listed], ["side_grasp"])
        self.assertEqual(listed[0]["instances"], 1)

        template = self.teacher.teach_grasp("side_grasp", block, SIDE_GRASP,
                                            table_normal=(0, 0, 1))
        self.assertGreater(template["template_id"], 0)
        self.assertGreater(template["key_point"][0], 0.02)  # on the +x face
        # Pose objects and dicts are the same pose.
        again = self.teacher.teach_grasp(
            "side_grasp", block, Pose(*SIDE_GRASP))
        self.assertEqual(again["key_point"], template["key_point"])
        self.teacher.teach_grasp(
            "side_grasp", block,
            {"position": SIDE_GRASP[0], "orientation": SIDE_GRASP[1]})
        grasps = self.robot.grasps()["grasps"]
        self.assertEqual(len(grasps), 3)
        self.assertEqual(grasps[0]["affordance"], "side_grasp")

        target = moved(block, 0.5, [0.2, 0.1, 0.0])
        plan = self.robot.plan_grasp(target, base=(0, 0, 0), max_reach=0.9)
        self.assertTrue(plan["found"], plan)
        pose = Pose.from_json(plan["grasp"]["pose"])
        self.assertAlmostEqual(sum(q * q for q in pose.orientation), 1, 5)
        self.assertEqual(plan["affordance"]["name"], "side_grasp")
        boxed = self.robot.plan_grasp(target, affordance="side_grasp",
                                      box_min=(-1, -1, -1), box_max=(1, 1, 1))
        self.assertTrue(boxed["found"])
        unreachable = self.robot.plan_grasp(target, base=(5, 5, 0),
                                            max_reach=0.5)
        self.assertFalse(unreachable["found"])
        self.assertTrue(unreachable["reason"])

        # A pose that points away from the object: 400, said plainly.
        away = ((0.5, 0.5, 0.5), (0.0, 0.0, 0.0, 1.0))
        e = self.assertEngramError("FAILED_PRECONDITION", 400,
                                   self.teacher.teach_grasp, "side_grasp",
                                   block, away)
        self.assertTrue(e.message)


class KnowledgeTransferTest(LiveServerTest):
    def test_export_import_bundle_and_batch_import(self):
        for i in range(2):
            self.teacher.teach("pillar", view("box", 80 + i))
        self.teacher.teach_affordance("top_grasp", grasp_block(3))
        bundle = self.admin.export()
        self.assertEqual(bundle["format"], "engram-knowledge")
        with Engramd() as other:
            target = Client(other.url, ADMIN)
            added = target.import_bundle(bundle)
            self.assertEqual(added["views"], len(bundle["views"]))
            self.assertEqual(added["affordance_instances"], 1)
            self.assertEqual(target.info()["counts"]["views"],
                             len(bundle["views"]))
            # Batch import of labelled views, split into several bundles.
            labelled = [("drum", view("can", 200 + i)) for i in range(5)]
            out = target.import_views(labelled, batch_bytes=20000)
            self.assertEqual(out["views"], 5)
            self.assertEqual(out["new_categories"], 1)
            self.assertGreaterEqual(out["requests"], 3)
            names = [c["name"] for c in target.categories()["categories"]]
            self.assertIn("drum", names)
            self.assertEngramError("PERMISSION_DENIED", 403,
                                   Client(other.url, ROBOT).import_bundle,
                                   bundle)
            target.close()

    def test_tokens(self):
        issued = self.admin.create_token("r9", "robot")
        self.assertEqual(issued["role"], "robot")
        r9 = Client(self.url, issued["token"])
        self.assertEqual(r9.info()["principal"]["name"], "r9")
        names = [t["name"] for t in self.admin.tokens()["tokens"]]
        self.assertIn("r9", names)
        self.assertEqual(self.admin.delete_token("r9"), {"deleted": "r9"})
        self.assertEngramError("UNAUTHENTICATED", 401, r9.info)
        self.assertEngramError("PERMISSION_DENIED", 403, self.teacher.tokens)

    def test_generic_request(self):
        self.assertEqual(self.robot.request("GET", "/healthz"),
                         {"status": "ok"})
        e = self.assertEngramError("NOT_FOUND", 404, self.robot.request,
                                   "GET", "/v1/nothing")
        self.assertIn("/v1/nothing", e.message)


class ErrorMappingTest(LiveServerTest):
    def test_401_without_or_with_a_wrong_token(self):
        e = self.assertEngramError("UNAUTHENTICATED", 401,
                                   Client(self.url).categories)
        self.assertIn("Authorization", e.message)
        self.assertFalse(e.connection_failed)
        self.assertEngramError("UNAUTHENTICATED", 401,
                               Client(self.url, "not-a-token").info)

    def test_403_for_a_role_without_the_permission(self):
        e = self.assertEngramError("PERMISSION_DENIED", 403, self.robot.teach,
                                   "crate", view("box", 1))
        self.assertIn("robot", e.message)
        self.assertEngramError("PERMISSION_DENIED", 403,
                               Client(self.url, READER).plan_grasp,
                               grasp_block())

    def test_404_for_unknown_names(self):
        self.assertEngramError("NOT_FOUND", 404, self.robot.category,
                               "unicorn")
        self.assertEngramError("NOT_FOUND", 404, self.admin.delete_category,
                               "unicorn")
        self.assertEngramError("NOT_FOUND", 404, self.admin.delete_token,
                               "nobody")

    def test_400_names_the_field(self):
        e = self.assertEngramError("INVALID_ARGUMENT", 400, self.teacher.teach,
                                   "crate", [[0, 0, 0], [1, 1, 1]])
        self.assertEqual(e.field, "/cloud/data")
        self.assertIn("at least 3", e.message)
        e = self.assertEngramError("INVALID_ARGUMENT", 400, self.teacher.teach,
                                   "bad name!", view("box", 2))
        self.assertEqual(e.field, "/name")
        nan = view("box", 3)
        nan[5][1] = float("nan")
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.robot.recognize, nan)
        self.assertTrue(e.field.startswith("/cloud"), e)
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.robot.recognize, view("box", 4),
                                   top=0)
        self.assertEqual(e.field, "/top")
        bad_pose = {"cloud": {"points": grasp_block()[:50]},
                    "affordance": "side_grasp",
                    "pose": {"position": [0, 0, 0],
                             "orientation": [0, 0, 0, 3]}}
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.teacher.request, "POST", "/v1/grasps",
                                   bad_pose)
        self.assertTrue(e.field.startswith("/pose/orientation"), e)
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.admin.create_token, "x", "wizard")
        self.assertIn("role", e.message)

    def test_413_for_a_body_over_the_limit(self):
        with Engramd(["--max-body-bytes", "100000"]) as small:
            c = Client(small.url, TEACHER)
            big = view("box", 5, n=20000)  # 240 kB of float32, base64'd
            e = self.assertEngramError("RESOURCE_EXHAUSTED", 413, c.teach,
                                       "crate", big)
            self.assertIn("100000", e.message)
            # The connection is usable afterwards.
            self.assertEqual(c.teach("crate", view("box", 6))["category"],
                             "crate")
            c.close()

    def test_idle_keep_alive_connection_is_reopened(self):
        c = Client(self.url, ROBOT)
        c.health()
        time.sleep(2.5)  # longer than the server's keep-alive timeout
        self.assertEqual(c.health(), {"status": "ok"})
        c.close()


class ConnectionFailureTest(unittest.TestCase):
    def test_no_server_is_unavailable_with_no_http_status(self):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()  # nothing listens there now
        with self.assertRaises(EngramError) as ctx:
            Client(f"http://127.0.0.1:{port}", timeout=2).health()
        self.assertEqual(ctx.exception.code, "UNAVAILABLE")
        self.assertIsNone(ctx.exception.http_status)
        self.assertTrue(ctx.exception.connection_failed)

    def test_a_server_that_never_answers_times_out(self):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        s.listen(1)  # accepts into the backlog, never answers
        try:
            url = f"http://127.0.0.1:{s.getsockname()[1]}"
            started = time.monotonic()
            with self.assertRaises(EngramError) as ctx:
                Client(url, timeout=0.3, retries=0).health()
            self.assertLess(time.monotonic() - started, 5)
            self.assertEqual(ctx.exception.code, "DEADLINE_EXCEEDED")
            self.assertTrue(ctx.exception.connection_failed)
        finally:
            s.close()


class _Scripted(http.server.BaseHTTPRequestHandler):
    """Answers with the next (status, body) of the server's script."""

    protocol_version = "HTTP/1.1"

    def _answer(self):
        length = int(self.headers.get("Content-Length") or 0)
        self.rfile.read(length)
        self.server.seen.append((self.command, self.path))
        status, body, headers = self.server.script.pop(0)
        data = body.encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        for k, v in headers.items():
            self.send_header(k, v)
        self.end_headers()
        self.wfile.write(data)

    do_GET = do_POST = _answer

    def log_message(self, *args):
        pass


class RetryTest(unittest.TestCase):
    """Retries on 503 only, against a scripted loopback server (engramd
    answers 503 only when its database is locked, which a test cannot
    arrange reliably)."""

    def serve(self, script):
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Scripted)
        server.script, server.seen = list(script), []
        threading.Thread(target=server.serve_forever, daemon=True).start()
        self.addCleanup(server.server_close)
        self.addCleanup(server.shutdown)
        return server, f"http://127.0.0.1:{server.server_address[1]}"

    def test_503_is_retried_then_succeeds(self):
        busy = '{"error":{"code":"UNAVAILABLE","message":"database is locked"}}'
        server, url = self.serve([(503, busy, {}),
                                  (503, busy, {"Retry-After": "0"}),
                                  (201, '{"category":"x"}', {})])
        c = Client(url, "t", retries=3, retry_backoff=0.01)
        self.assertEqual(c.teach("x", view("box", 1)), {"category": "x"})
        self.assertEqual(len(server.seen), 3)

    def test_503_gives_up_after_the_retries(self):
        busy = '{"error":{"code":"UNAVAILABLE","message":"database is locked"}}'
        server, url = self.serve([(503, busy, {})] * 3)
        c = Client(url, "t", retries=2, retry_backoff=0.01)
        with self.assertRaises(EngramError) as ctx:
            c.info()
        self.assertEqual(ctx.exception.code, "UNAVAILABLE")
        self.assertEqual(ctx.exception.http_status, 503)
        self.assertEqual(ctx.exception.message, "database is locked")
        self.assertEqual(len(server.seen), 3)

    def test_other_errors_are_not_retried(self):
        for status in (500, 502, 504, 400, 409):
            server, url = self.serve([(status, "not json", {})] * 2)
            c = Client(url, "t", retries=3, retry_backoff=0.01)
            with self.assertRaises(EngramError) as ctx:
                c.teach("x", view("box", 1))
            self.assertEqual(ctx.exception.http_status, status)
            self.assertIn("not json", ctx.exception.message)
            self.assertEqual(len(server.seen), 1, status)
        self.assertEqual(ctx.exception.code, "ALREADY_EXISTS")


class LocalValidationTest(unittest.TestCase):
    def test_bad_arguments_name_the_argument(self):
        with self.assertRaisesRegex(ValueError, r"points\[1\]"):
            Cloud.from_points([[0, 0, 0], [1, 2]])
        with self.assertRaisesRegex(TypeError, r"points\[0\]"):
            Cloud.from_points([["a", 0, 0]])
        with self.assertRaisesRegex(ValueError, "buffer"):
            Cloud.from_buffer(b"\x00" * 13)
        with self.assertRaisesRegex(ValueError, "pose.orientation"):
            Client().teach_grasp("a", [[0, 0, 0]] * 3,
                                 ((0, 0, 0), (0, 0, 0, 2)))
        with self.assertRaisesRegex(ValueError, "base and max_reach"):
            Client().plan_grasp([[0, 0, 0]] * 3, base=(0, 0, 0))
        with self.assertRaisesRegex(ValueError, "url"):
            Client("ftp://x")
        with self.assertRaisesRegex(ValueError, "not a PCD"):
            Cloud.from_pcd(b"ply\nformat ascii 1.0\n")
        with self.assertRaisesRegex(ValueError, r"\.pcd"):
            as_cloud("view.ply")

    def test_field_of_an_error(self):
        self.assertEqual(EngramError("INVALID_ARGUMENT",
                                     "/cloud/points/3/1: not finite").field,
                         "/cloud/points/3/1")
        self.assertIsNone(EngramError("NOT_FOUND", "no category 'x'").field)

    def test_version_matches_pyproject(self):
        import engram_client
        here = os.path.dirname(os.path.abspath(__file__))
        path = os.path.join(here, "..", "..", "clients", "python",
                            "pyproject.toml")
        with open(path) as f:
            self.assertIn(f'version = "{engram_client.__version__}"', f.read())


if __name__ == "__main__":
    unittest.main()
