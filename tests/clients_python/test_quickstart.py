"""The README's quick start, run block by block as a new user runs it (in a
second terminal, with the server of scripts/run.sh up): the setup block,
then the curl, Python and CLI blocks, each against a fresh engramd, each
ending with a taught and recognised mug.

The test plays scripts/run.sh's part: it writes var/tokens.txt in the same
format and starts engramd with it, on a free port instead of 8080."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import tempfile
import unittest

from engramd_testing import SOURCE_DIR, Engramd, binary

DOC = os.path.join(SOURCE_DIR, "README.md")


def quickstart_blocks(doc: str) -> dict:
    with open(doc) as f:
        text = f.read()
    blocks = dict(re.findall(
        r"<!-- quickstart:(\w+) -->\n```sh\n(.*?)```", text, re.S))
    return blocks


class QuickstartTest(unittest.TestCase):
    doc = DOC

    @classmethod
    def setUpClass(cls):
        cls.blocks = quickstart_blocks(cls.doc)
        engram = binary("ENGRAM", "tools/engram")
        build_dir = os.path.dirname(os.path.dirname(engram))
        cls.dir = tempfile.mkdtemp(prefix="engram_quickstart_")
        # A checkout as the commands see it: build/, clients/, var/.
        os.symlink(build_dir, os.path.join(cls.dir, "build"))
        os.symlink(os.path.join(SOURCE_DIR, "clients"),
                   os.path.join(cls.dir, "clients"))
        os.mkdir(os.path.join(cls.dir, "var"))
        with open(os.path.join(cls.dir, "var", "tokens.txt"), "w") as f:
            f.write("# name role secret (engramd --tokens); keep this file "
                    "private\n")
            for role in ("admin", "teacher", "robot", "reader"):
                f.write(f"{role} {role} egt_quickstart_{role}_0123456789\n")
        # The setup block makes the views once; each variant then runs with
        # its exports, against a fresh server.
        cls.run_script(cls.blocks["setup"], "http://127.0.0.1:8080")
        cls.exports = "".join(line + "\n" for line in
                              cls.blocks["setup"].splitlines()
                              if line.startswith("export "))

    @classmethod
    def run_script(cls, script: str, url: str) -> subprocess.CompletedProcess:
        env = dict(os.environ, PIP_NO_INDEX="1",
                   PIP_DISABLE_PIP_VERSION_CHECK="1")
        env.pop("PYTHONPATH", None)  # the Python block uses what it installs
        run = subprocess.run(["bash", "-euo", "pipefail", "-c",
                              script.replace("http://127.0.0.1:8080", url)],
                             cwd=cls.dir, env=env, capture_output=True,
                             text=True, timeout=600)
        if run.returncode != 0:
            raise AssertionError(f"{script}\n{run.stdout}\n{run.stderr}")
        return run

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def run_blocks(self, name: str) -> str:
        self.assertIn("setup", self.blocks)
        self.assertIn(name, self.blocks)
        server_dir = tempfile.mkdtemp(prefix="engram_quickstart_db_")
        self.addCleanup(shutil.rmtree, server_dir, True)
        server = Engramd(["--tokens", os.path.join(self.dir, "var",
                                                   "tokens.txt")],
                         tokens=False, directory=server_dir).start()
        self.addCleanup(server.stop)
        return self.run_script(self.exports + self.blocks[name],
                               server.url).stdout

    def test_curl(self):
        if shutil.which("curl") is None:
            self.skipTest("curl is not installed (scripts/install_deps.sh "
                          "adds it)")
        out = self.run_blocks("curl")
        answers = [json.loads(line) for line in out.splitlines()
                   if line.startswith("{")]
        self.assertEqual([a["category"] for a in answers],
                         ["mug", "mug", "box", "box", "mug"], out)
        self.assertEqual([a["category_views"] for a in answers[:4]],
                         [1, 2, 1, 2])
        self.assertEqual(answers[-1]["scores"][0],
                         {**answers[-1]["scores"][0], "category": "mug",
                          "posterior": 1.0})

    def test_python(self):
        out = self.run_blocks("python")
        self.assertEqual(out.strip().splitlines()[-1], "mug 1.0", out)

    def test_cli(self):
        out = self.run_blocks("cli")
        self.assertIn("var/mug1.pcd: taught mug (view 1; mug has 1 views; "
                      "new category)", out)
        self.assertIn("var/mug3.pcd: mug (confidence 1.000, posterior 1.000); "
                      "affordance "
                      "Unknown\n  top: mug 1.000 box 0.000", out)


if __name__ == "__main__":
    unittest.main()
