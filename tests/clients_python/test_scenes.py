"""The scene methods of engram_client.Client against a live engramd: posting
scenes (a PCD file, and an organized xyz32 cloud that keeps its NaN
points), the world model, the display scene with cheap polling, every
teaching action by TrackID, and the errors (404 naming the robot or the
track, 403 for a reader posting a scene, 400 naming the field).

The scenes come from `engram datagen --mode scenes` (organized 640x480, the
camera frame, mOSD labels): three objects of categories that detection
segments as one object each (docs/scenes.md)."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import tempfile
import unittest

from engramd_testing import binary, read_scene_pcd
from live_server import LiveServerTest

from engram_client import Client, Cloud, Pose, decode_points
from engram_client.pose import _quaternion_of_columns


def top_down_grasp(obj, normal):
    """A pose 6 cm above the object's box centre approaching down the table
    normal (the kinesthetic demonstration of these tests)."""
    c = obj["box"]["center"]
    half = 0.5 * max(obj["box"]["dimensions"])
    return Pose.approaching([c[i] + (half + 0.06) * normal[i]
                             for i in range(3)], [-v for v in normal])


class SceneTest(LiveServerTest):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="engram_scenes_")
        subprocess.run([binary("ENGRAM", "tools/engram"), "datagen", cls.dir,
                        "--mode", "scenes", "--scenes", "1", "--objects",
                        "3,3", "--categories", "can,cereal_box,jar",
                        "--seed", "3"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.pcd = os.path.join(cls.dir, "scene_1.pcd")
        with open(os.path.join(cls.dir, "scene_1.json")) as f:
            cls.truth = json.load(f)
        cls.normal = cls.truth["table_normal"]
        super().setUpClass()

    @classmethod
    def tearDownClass(cls):
        super().tearDownClass()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def post(self, robot, client=None):
        return (client or self.robot).post_scene(
            robot, Cloud.from_pcd(self.pcd, "camera"),
            table_normal=self.normal)

    def check_object(self, o):
        self.assertGreater(o["track_id"], 0)
        self.assertEqual(len(o["box"]["center"]), 3)
        self.assertEqual(len(o["box"]["dimensions"]), 3)
        q = o["box"]["orientation"]
        self.assertAlmostEqual(math.sqrt(sum(v * v for v in q)), 1.0, 5)
        self.assertGreater(o["points"], 100)
        self.assertEqual(o["missed"], 0)
        self.assertLessEqual(o["first_frame"], o["last_frame"])

    def test_pcd_scene_world_model_and_robots(self):
        out = self.post("pcd_bot")
        self.assertEqual(out["robot"], "pcd_bot")
        self.assertEqual(out["frame"], 1)
        self.assertIsNotNone(out["table"])
        n = out["table"]["normal"]
        self.assertGreater(sum(a * b for a, b in zip(n, self.normal)), 0.95)
        self.assertEqual(len(out["objects"]), len(self.truth["objects"]))
        for o in out["objects"]:
            self.check_object(o)
            self.assertIsNone(o["category"])  # nothing taught yet
            self.assertNotIn("indices", o)
        for stage in ("decode", "filter", "plane", "clusters", "descriptors",
                      "recognition", "total"):
            self.assertGreaterEqual(out["timing_ms"][stage], 0.0)
        # The same scene again: the same tracks, one frame later.
        again = self.post("pcd_bot")
        self.assertEqual(again["frame"], 2)
        self.assertEqual(sorted(o["track_id"] for o in again["objects"]),
                         sorted(o["track_id"] for o in out["objects"]))
        world = self.reader.objects("pcd_bot")
        self.assertEqual(world["robot"], "pcd_bot")
        self.assertEqual(world["frame"], 2)
        self.assertEqual(sorted(o["track_id"] for o in world["objects"]),
                         sorted(o["track_id"] for o in out["objects"]))
        first = world["objects"][0]
        # One object answers as in the list, with the epoch the list and the
        # scenes carry once for all.
        self.assertRegex(out["epoch"], r"^[0-9a-f]{24}\.\d+$")
        self.assertEqual(again["epoch"], out["epoch"])
        self.assertEqual(world["epoch"], out["epoch"])
        one = self.reader.object("pcd_bot", first["track_id"])
        self.assertEqual(one.pop("epoch"), out["epoch"])
        self.assertEqual(one, first)
        robots = {r["robot"]: r for r in self.reader.robots()["robots"]}
        self.assertEqual(robots["pcd_bot"]["frames"], 2)
        self.assertEqual(robots["pcd_bot"]["objects"], len(out["objects"]))
        self.assertRegex(robots["pcd_bot"]["updated"],
                         r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d")

    def test_organized_xyz32_keeps_nan_points_and_indices_are_pixels(self):
        xyz, labels, width, height = read_scene_pcd(self.pcd)
        self.assertEqual((width, height), (640, 480))
        self.assertIn(b"\x00\x00\xc0\x7f", xyz)  # float32 NaN: no return
        out = self.robot.post_scene("organized_bot", xyz, width, height,
                                    table_normal=self.normal,
                                    include_indices=True, frame="camera")
        self.assertEqual(len(out["objects"]), len(self.truth["objects"]))
        truth_labels = {o["label"] for o in self.truth["objects"]}
        seen = set()
        for o in out["objects"]:
            self.check_object(o)
            indices = o["indices"]
            self.assertEqual(len(indices), o["points"])
            self.assertTrue(all(0 <= i < width * height for i in indices))
            votes = {}
            for i in indices:
                votes[labels[i]] = votes.get(labels[i], 0) + 1
            label, count = max(votes.items(), key=lambda kv: kv[1])
            self.assertIn(label, truth_labels)
            self.assertGreater(count, 0.9 * len(indices))
            seen.add(label)
        self.assertEqual(seen, truth_labels, "each object found once")
        # Without the layout the NaN points are refused, naming the field.
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.robot.post_scene, "organized_bot",
                                   xyz)
        self.assertTrue(e.field.startswith("/cloud"), e)

    def test_sensor_pose_gives_the_up_direction(self):
        # X_WS with the table frame as the world: the inverse of the
        # generator's X_CT (row-major 4x4).
        m = self.truth["table"]["X_CT"]
        R_CT = [[m[4 * r + c] for c in range(3)] for r in range(3)]
        t_CT = [m[4 * r + 3] for r in range(3)]
        columns = [R_CT[r] for r in range(3)]  # columns of R_TC = R_CT^T
        position = [-sum(R_CT[r][c] * t_CT[r] for r in range(3))
                    for c in range(3)]
        X_TC = Pose(tuple(position), _quaternion_of_columns(*columns))
        out = self.robot.post_scene("pose_bot",
                                    Cloud.from_pcd(self.pcd, "camera"),
                                    sensor_pose=X_TC)
        n = out["table"]["normal"]
        self.assertGreater(sum(a * b for a, b in zip(n, self.normal)), 0.95)
        self.assertEqual(len(out["objects"]), len(self.truth["objects"]))
        # The pose is used: a sensor said to look along the world's up
        # direction (identity) sees no table within 30 degrees of up, and
        # the answer says so (table null, no objects).
        wrong = self.robot.post_scene("pose_bot",
                                      Cloud.from_pcd(self.pcd, "camera"),
                                      sensor_pose=((0, 0, 0), (0, 0, 0, 1)))
        self.assertIsNone(wrong["table"])
        self.assertEqual(wrong["objects"], [])
        with self.assertRaisesRegex(ValueError, "sensor_pose"):
            self.robot.post_scene("pose_bot", Cloud.from_pcd(self.pcd),
                                  sensor_pose=((0, 0, 0), (0, 0, 0, 2)))

    def test_base_frame_cloud_with_viewpoint(self):
        # The scene moved into the table frame T (a robot's base frame): the
        # points X_TC * p, the camera at X_TC's translation.
        import array
        xyz, _, width, height = read_scene_pcd(self.pcd)
        m = self.truth["table"]["X_CT"]
        R = [[m[4 * r + c] for c in range(3)] for r in range(3)]  # R_CT
        t = [m[4 * r + 3] for r in range(3)]
        eye = [-sum(R[r][c] * t[r] for r in range(3)) for c in range(3)]
        cam = array.array("f", xyz)
        base = array.array("f", cam)
        for i in range(0, len(cam), 3):
            p = cam[i:i + 3]
            for c in range(3):  # R_TC = R_CT^T
                base[i + c] = (R[0][c] * p[0] + R[1][c] * p[1] +
                               R[2][c] * p[2] + eye[c])
        in_cam = self.robot.post_scene("camera_bot", xyz, width, height,
                                       table_normal=self.normal,
                                       frame="camera")
        in_base = self.robot.post_scene("base_bot", base.tobytes(), width,
                                        height, table_normal=[0, 0, 1],
                                        frame="base", viewpoint=eye)
        self.assertEqual(len(in_base["objects"]), len(in_cam["objects"]))
        self.assertGreater(in_base["table"]["normal"][2], 0.999)
        for a, b in zip(in_cam["objects"], in_base["objects"]):
            c = a["box"]["center"]
            moved = [sum(R[r][k] * c[r] for r in range(3)) + eye[k]
                     for k in range(3)]
            self.assertLess(math.dist(moved, b["box"]["center"]), 0.003)
        with self.assertRaisesRegex(ValueError, "viewpoint"):
            self.robot.post_scene("base_bot", base.tobytes(), width, height,
                                  viewpoint=[0, 0, float("nan")])

    def test_latest_scene_and_polling(self):
        out = self.post("display_bot")
        scene = self.reader.latest_scene("display_bot")
        self.assertEqual(scene["frame"], out["frame"])
        self.assertEqual(scene["encoding"], "xyzrgb32")
        self.assertGreater(scene["count"], 1000)
        self.assertLessEqual(scene["count"], 60000)
        points = decode_points(scene)
        self.assertEqual(len(points), scene["count"])
        self.assertTrue(all(len(p) == 6 and all(math.isfinite(v) for v in p)
                            for p in points))
        self.assertTrue(all(0 <= v <= 255 for p in points for v in p[3:]))
        with self.assertRaisesRegex(ValueError, "encoding"):
            decode_points({"encoding": "pcd", "data": ""})
        self.assertIsNone(self.reader.latest_scene("display_bot",
                                                   after=out["frame"]))
        self.assertEqual(self.reader.latest_scene(
            "display_bot", after=out["frame"] - 1)["frame"], out["frame"])

    def test_teaching_by_track_id(self):
        out = self.post("teach_bot", self.teacher)
        objects = sorted(out["objects"], key=lambda o: o["track_id"])
        a, b = objects[0]["track_id"], objects[1]["track_id"]
        r = self.teacher.teach_track("teach_bot", a, "scene_thing_a")
        self.assertEqual(r["category"], "scene_thing_a")
        self.assertTrue(r["created_category"])
        self.assertFalse(r["correction"])
        self.teacher.teach_track("teach_bot", b, "scene_thing_b")
        asked = self.robot.recognize_track("teach_bot", a)
        self.assertEqual(asked["category"], "scene_thing_a")
        self.assertTrue(asked["scores"])
        # The world model shows the taught category now.
        self.assertEqual(self.robot.object("teach_bot", a)["category"],
                         "scene_thing_a")
        fixed = self.teacher.teach_track("teach_bot", b, "scene_thing_a",
                                         correction=True)
        self.assertTrue(fixed["correction"])
        self.assertEqual(fixed["category"], "scene_thing_a")
        aff = self.teacher.teach_track_affordance("teach_bot", a,
                                                  "scene_top_grasp")
        self.assertEqual(aff["affordance"], "scene_top_grasp")
        grasp = self.teacher.teach_track_grasp(
            "teach_bot", a, top_down_grasp(objects[0], out["table"]["normal"]),
            "scene_top_grasp")
        self.assertEqual(grasp["affordance"], "scene_top_grasp")
        self.assertGreater(grasp["template_id"], 0)
        plan = self.robot.plan_track_grasp("teach_bot", a)
        self.assertTrue(plan["found"], plan)
        self.assertEqual(plan["affordance"]["name"], "scene_top_grasp")
        Pose.from_json(plan["grasp"]["pose"])  # a valid pose
        named = self.robot.plan_track_grasp("teach_bot", b,
                                            affordance="scene_top_grasp")
        self.assertIn("found", named)
        # A workspace nothing of the table is in: nothing reachable.
        far = self.robot.plan_track_grasp("teach_bot", a, base=[50, 50, 50],
                                          max_reach=0.1)
        self.assertFalse(far["found"])
        self.assertTrue(far["reason"])

    def test_stale_epoch_is_409_naming_both(self):
        out = self.post("epoch_bot", self.teacher)
        track = out["objects"][0]["track_id"]
        epoch = out["epoch"]
        # The current epoch is accepted, in the body or the query.
        self.assertIn("scores", self.robot.recognize_track(
            "epoch_bot", track, epoch=epoch))
        self.assertEqual(self.reader.object("epoch_bot", track,
                                            epoch=epoch)["epoch"], epoch)
        stale = "0" * 24 + ".1"
        for call, args in (
                (self.reader.object, ("epoch_bot", track)),
                (self.teacher.teach_track, ("epoch_bot", track, "x")),
                (self.robot.recognize_track, ("epoch_bot", track)),
                (self.teacher.teach_track_affordance,
                 ("epoch_bot", track, "x")),
                (self.teacher.teach_track_grasp,
                 ("epoch_bot", track, ((0, 0, 1), (0, 0, 0, 1)), "x")),
                (self.robot.plan_track_grasp, ("epoch_bot", track))):
            e = self.assertEngramError("ABORTED", 409, call, *args,
                                       epoch=stale)
            self.assertIn(stale, e.message)
            self.assertIn(epoch, e.message)
        # A robot this server has no memory of: stale too, whatever the
        # TrackID.
        e = self.assertEngramError("ABORTED", 409, self.robot.recognize_track,
                                   "never_bot", 1, epoch=epoch)
        self.assertIn("never_bot", e.message)

    def test_404_names_the_robot_or_the_track(self):
        e = self.assertEngramError("NOT_FOUND", 404, self.reader.objects,
                                   "ghost_bot")
        self.assertIn("ghost_bot", e.message)
        self.assertEngramError("NOT_FOUND", 404, self.reader.latest_scene,
                               "ghost_bot")
        self.assertEngramError("NOT_FOUND", 404, self.robot.recognize_track,
                               "ghost_bot", 1)
        self.post("lost_bot")
        e = self.assertEngramError("NOT_FOUND", 404, self.reader.object,
                                   "lost_bot", 999)
        self.assertIn("999", e.message)
        for call, args in (
                (self.teacher.teach_track, ("lost_bot", 999, "x")),
                (self.robot.recognize_track, ("lost_bot", 999)),
                (self.teacher.teach_track_affordance,
                 ("lost_bot", 999, "x")),
                (self.teacher.teach_track_grasp,
                 ("lost_bot", 999, ((0, 0, 1), (0, 0, 0, 1)), "x")),
                (self.robot.plan_track_grasp, ("lost_bot", 999))):
            e = self.assertEngramError("NOT_FOUND", 404, call, *args)
            self.assertIn("999", e.message)

    def test_403_reader_posting_and_robot_teaching(self):
        e = self.assertEngramError("PERMISSION_DENIED", 403, self.post,
                                   "reader_bot", self.reader)
        self.assertIn("reader", e.message)
        out = self.post("role_bot")
        track = out["objects"][0]["track_id"]
        self.assertEngramError("PERMISSION_DENIED", 403,
                               self.robot.teach_track, "role_bot", track, "x")
        self.assertEngramError("PERMISSION_DENIED", 403,
                               self.reader.plan_track_grasp, "role_bot", track)
        self.assertEngramError("UNAUTHENTICATED", 401,
                               Client(self.url).robots)

    def test_400_names_the_field(self):
        pts = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.robot.post_scene, "field_bot", pts,
                                   width=3, height=2)
        self.assertEqual(e.field, "/cloud/width")
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.robot.post_scene, "bad robot!",
                                   Cloud.from_pcd(self.pcd))
        self.assertIn("robot", e.message)
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.robot.request, "GET",
                                   "/v1/robots/field_bot/scene?after=soon")
        self.assertEqual(e.field, "/after")
        out = self.post("field_bot")
        track = out["objects"][0]["track_id"]
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.teacher.teach_track, "field_bot",
                                   track, "no good!")
        self.assertTrue(e.field.startswith("/category"), e)
        e = self.assertEngramError("INVALID_ARGUMENT", 400,
                                   self.teacher.request, "POST",
                                   f"/v1/robots/field_bot/objects/{track}"
                                   "/grasps", {"affordance": "x"})
        self.assertTrue(e.field.startswith("/pose"), e)

    def test_bad_arguments_name_the_argument(self):
        with self.assertRaisesRegex(ValueError, "width and height"):
            self.robot.post_scene("r", [[0, 0, 0]] * 3, width=3)
        with self.assertRaisesRegex(ValueError, "track_id"):
            self.robot.object("r", -1)
        with self.assertRaisesRegex(ValueError, "track_id"):
            self.robot.object("r", "3")
        with self.assertRaisesRegex(ValueError, "after"):
            self.robot.latest_scene("r", after=-2)
        with self.assertRaisesRegex(ValueError, "robot"):
            self.robot.objects("")
        with self.assertRaisesRegex(ValueError, "direction"):
            Pose.approaching((0, 0, 0), (0, 0, 0))


if __name__ == "__main__":
    unittest.main()
