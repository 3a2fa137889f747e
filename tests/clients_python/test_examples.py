"""The examples of clients/python/examples and clients/cpp/examples, run as
a user runs them against a live engramd, on data made by `engram datagen`:
teach_from_folder, batch_import and clear_table (which generates its
scenes itself, `engram datagen --mode scenes --remove ...`)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

from engramd_testing import (ADMIN, ROBOT, SOURCE_DIR, TEACHER, Engramd,
                             binary)

from engram_client import Client

PY_EXAMPLES = os.path.join(SOURCE_DIR, "clients", "python", "examples")


def cpp_example(name: str) -> str:
    folder = os.environ.get("ENGRAM_CPP_EXAMPLES") or os.path.join(
        SOURCE_DIR, "build", "clients", "cpp", "examples")
    path = os.path.join(folder, f"engram_example_{name}")
    if not os.access(path, os.X_OK):
        raise unittest.SkipTest(f"{path} is not built")
    return path


class ExamplesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="engram_examples_")
        cls.data = os.path.join(cls.dir, "data")
        subprocess.run([binary("ENGRAM", "tools/engram"), "datagen", cls.data,
                        "--categories", "mug,bowl,can", "--instances", "2",
                        "--views-per-pose", "2", "--seed", "5"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.views = sorted(
            os.path.join(root, f) for root, _, files in os.walk(cls.data)
            for f in files if f.endswith(".pcd"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def setUp(self):
        self.server = Engramd().start()
        self.addCleanup(self.server.__exit__)

    def run_example(self, command, token):
        env = dict(os.environ, ENGRAM_URL=self.server.url, ENGRAM_TOKEN=token)
        return subprocess.run(command, env=env, capture_output=True,
                              text=True, timeout=300)

    def held_out(self, category):
        return os.path.join(self.data, category, f"{category}_2",
                            f"{category}_2_1.pcd")

    def check_teach_from_folder(self, command):
        for category in ("mug", "bowl", "can"):
            folder = os.path.join(self.data, category, f"{category}_1")
            asks = [self.held_out(category)]
            args = ([category, folder, "--ask"] + asks
                    if command[0] == sys.executable else
                    [category, folder] + asks)
            run = self.run_example(command + args, TEACHER)
            self.assertEqual(run.returncode, 0, run.stderr)
            self.assertIn(f"; {category} has ", run.stdout)
            # An answer for the held-out view (which one is the model's
            # business, tested in tests/models).
            self.assertRegex(run.stdout, re.escape(asks[0]) +
                             r": ((mug|bowl|can) \(|Unknown \(nearest "
                             r"(mug|bowl|can), )confidence [0-9.]+, "
                             r"posterior [0-9.]+\); affordance ")
        counts = Client(self.server.url, TEACHER).info()["counts"]
        taught = sum(1 for v in self.views if f"_1{os.sep}" in v)
        self.assertEqual(counts["views"], taught)
        self.assertEqual(counts["categories"], 3)
        # A refusal is reported, with the server's code, and exit 1.
        bad = self.run_example(command + ["no/good", os.path.join(
            self.data, "mug")], TEACHER)
        self.assertEqual(bad.returncode, 1)
        self.assertIn("INVALID_ARGUMENT", bad.stderr)

    def check_batch_import(self, command):
        run = self.run_example(command + [self.data, "--batch-mb", "0.3"],
                               TEACHER)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertIn(f"imported {len(self.views)} views of 3 categories "
                      "(3 new) in ", run.stdout)
        requests = int(run.stdout.split(" requests")[0].split()[-1])
        self.assertGreater(requests, 1)
        listed = Client(self.server.url, ADMIN).categories()
        self.assertEqual(sorted(c["name"] for c in listed["categories"]),
                         ["bowl", "can", "mug"])
        self.assertEqual(listed["total_views"], len(self.views))
        # Import is for teachers and admins; a robot is told so.
        refused = self.run_example(command + [self.data], ROBOT)
        self.assertEqual(refused.returncode, 1)
        self.assertIn("PERMISSION_DENIED", refused.stderr)

    def check_clear_table(self, command, robot, seed):
        engram = binary("ENGRAM", "tools/engram")
        # A generous deadline per answer: the suite also runs against the
        # sanitizer build on a shared 2-core machine, where one grasp plan
        # has taken more than the examples' default 30 s.
        run = self.run_example(command + [
            "--engram", engram, "--robot", robot, "--objects", "3", "--seed",
            str(seed), "--timeout", "600"], TEACHER)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        placed = int(re.search(r"the generator placed (\d+);",
                               run.stdout).group(1))
        self.assertGreaterEqual(placed, 1)
        taught = re.findall(r"^  taught track \d+: \w+, top_grasp \(grasp "
                            r"template \d+\)$", run.stdout, re.M)
        self.assertGreaterEqual(len(taught), placed)
        # Every step planned a grasp pose for the nearest object, and one
        # object left the table after it.
        number = r"(-?\d+\.\d+)"
        steps = re.findall(r"^step \d+: \d+ on the table; nearest is track "
                           r"\d+ \(\w+, [0-9.]+\) at .*; grasp at \(" +
                           ", ".join([number] * 3) + r"\) \(top_grasp, "
                           r"template \d+\)$", run.stdout, re.M)
        removed = re.findall(r"^  removed the \w+; scene \d+ shows tracks",
                             run.stdout, re.M)
        self.assertEqual(len(steps), placed, run.stdout)
        self.assertEqual(len(removed), placed, run.stdout)
        self.assertRegex(run.stdout, rf"table clear after {placed} grasps\n$")
        # The server's world model agrees: nothing seen on the table.
        world = Client(self.server.url, TEACHER).objects(robot)
        self.assertEqual([o for o in world["objects"] if o["missed"] == 0],
                         [])
        # Teaching needs a teacher: a robot token is refused, exit 1.
        refused = self.run_example(command + [
            "--engram", engram, "--robot", robot + "_2", "--seed",
            str(seed)], ROBOT)
        self.assertEqual(refused.returncode, 1)
        self.assertIn("PERMISSION_DENIED", refused.stderr)

    def test_python_clear_table(self):
        self.check_clear_table(
            [sys.executable, os.path.join(PY_EXAMPLES, "clear_table.py")],
            "py_clear", 1)

    def test_cpp_clear_table(self):
        # Seed 4's layout has an object that detection splits in two
        # (two tracks): both leave the table with it.
        self.check_clear_table([cpp_example("clear_table")], "cpp_clear", 4)

    def test_python_teach_from_folder(self):
        self.check_teach_from_folder(
            [sys.executable, os.path.join(PY_EXAMPLES, "teach_from_folder.py")])

    def test_python_batch_import(self):
        self.check_batch_import(
            [sys.executable, os.path.join(PY_EXAMPLES, "batch_import.py")])

    def test_cpp_teach_from_folder(self):
        self.check_teach_from_folder([cpp_example("teach_from_folder")])

    def test_cpp_batch_import(self):
        self.check_batch_import([cpp_example("batch_import")])


if __name__ == "__main__":
    unittest.main()
