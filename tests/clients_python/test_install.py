"""`pip install ./clients/python` with no network, as a user on a fresh
machine does it: into a new virtual environment, then the installed client
talks to a live engramd.

The environment reuses the system's pip (Debian's python3-pip) when there is
one, which takes a second instead of the ten that ensurepip needs; pip's
build isolation is on either way, so the build gets nothing from the
system."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import textwrap
import unittest
import zipfile

from engramd_testing import SOURCE_DIR, TEACHER, Engramd, view

PACKAGE = os.path.join(SOURCE_DIR, "clients", "python")


class InstallTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="engram_install_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def make_venv(self) -> str:
        venv = os.path.join(self.dir, "venv")
        has_pip = subprocess.run([sys.executable, "-m", "pip", "--version"],
                                 capture_output=True).returncode == 0
        args = ["--system-site-packages", "--without-pip"] if has_pip else []
        made = subprocess.run([sys.executable, "-m", "venv", *args, venv],
                              capture_output=True, text=True)
        if made.returncode != 0:
            self.skipTest("python3 -m venv is not available (Debian: "
                          f"python3-venv): {made.stderr.strip()}")
        return os.path.join(venv, "bin", "python")

    def test_pip_install_offline_then_use(self):
        python = self.make_venv()
        # --no-index: any attempt to reach a package index fails the test.
        env = dict(os.environ, PIP_NO_INDEX="1",
                   PIP_DISABLE_PIP_VERSION_CHECK="1")
        env.pop("PYTHONPATH", None)
        installed = subprocess.run(
            [python, "-m", "pip", "install", "--no-index", PACKAGE],
            capture_output=True, text=True, env=env, timeout=300)
        self.assertEqual(installed.returncode, 0,
                         installed.stdout + installed.stderr)
        with Engramd() as server:
            script = textwrap.dedent(f"""
                import engram_client, json, sys
                assert engram_client.__file__.startswith(sys.prefix), (
                    engram_client.__file__)
                c = engram_client.Client({server.url!r}, {TEACHER!r})
                r = c.teach("crate", json.loads(sys.stdin.read()))
                print(engram_client.__version__, r["category"],
                      r["category_views"])
                """)
            run = subprocess.run([python, "-c", script], input=repr(
                view("box", 1)).replace("'", '"'), capture_output=True,
                text=True, env=env, cwd=self.dir, timeout=60)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertEqual(run.stdout.split(), ["0.1.0", "crate", "1"])

    def test_the_wheel_holds_the_package_and_its_metadata(self):
        sys.path.insert(0, os.path.join(PACKAGE, "build_backend"))
        try:
            import engram_build
        finally:
            sys.path.pop(0)
        name = engram_build.build_wheel(self.dir)
        self.assertEqual(name, "engram_client-0.1.0-py3-none-any.whl")
        with zipfile.ZipFile(os.path.join(self.dir, name)) as z:
            names = set(z.namelist())
            metadata = z.read("engram_client-0.1.0.dist-info/METADATA").decode()
            record = z.read("engram_client-0.1.0.dist-info/RECORD").decode()
        for module in ("__init__", "client", "cloud", "errors", "pose"):
            self.assertIn(f"engram_client/{module}.py", names)
        self.assertIn("engram_client/py.typed", names)
        self.assertIn("Requires-Python: >=3.9", metadata)
        self.assertIn('Requires-Dist: numpy; extra == "numpy"', metadata)
        self.assertEqual(len(record.splitlines()), len(names))
        sdist = engram_build.build_sdist(self.dir)
        self.assertTrue(os.path.exists(os.path.join(self.dir, sdist)))


if __name__ == "__main__":
    unittest.main()
