"""Helpers for the Python client tests: a real engramd child process on an
OS-chosen loopback port (the mechanism of tests/server/engramd_testing.h),
a tokens file with one token per role, and seeded synthetic object views.

The binaries come from the environment that tests/clients_python's CMake
entry sets (ENGRAMD, ENGRAM); run by hand, they default to build/.
"""

from __future__ import annotations

import math
import os
import random
import shutil
import subprocess
import tempfile
import time
import unittest
from typing import List, Optional, Sequence

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))))

ADMIN = "admin-secret-0123456789"
TEACHER = "teacher-secret-0123456789"
ROBOT = "robot-secret-0123456789"
READER = "reader-secret-0123456789"


def binary(env: str, relative: str) -> str:
    """The path of a built binary, or SkipTest when it is not built."""
    path = os.environ.get(env) or os.path.join(SOURCE_DIR, "build", relative)
    if not os.access(path, os.X_OK):
        raise unittest.SkipTest(f"{path} is not built (set {env} or build "
                                "the project first)")
    return path


class Engramd:
    """A child engramd with a fresh database in a temporary directory.

    ``with Engramd() as server: Client(server.url, token=TEACHER)``.
    """

    def __init__(self, extra: Sequence[str] = (), tokens: bool = True,
                 directory: Optional[str] = None) -> None:
        self._own_dir = directory is None
        self.dir = directory or tempfile.mkdtemp(prefix="engram_pytest_")
        self.db = os.path.join(self.dir, "k.db")
        self.extra = list(extra)
        self.tokens = tokens
        self.process: Optional[subprocess.Popen] = None
        self.port = 0

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def start(self) -> "Engramd":
        port_file = os.path.join(self.dir, f"port.{time.monotonic_ns()}")
        args = [binary("ENGRAMD", "server/engramd"), "--db", self.db,
                "--listen", "127.0.0.1:0", "--port-file", port_file,
                "--quiet"]
        if self.tokens:
            path = os.path.join(self.dir, "tokens.txt")
            with open(path, "w") as f:
                f.write(f"ada admin {ADMIN}\ntom teacher {TEACHER}\n"
                        f"r2 robot {ROBOT}\nviewer reader {READER}\n")
            args += ["--tokens", path]
        args += self.extra
        self.log_path = port_file + ".log"
        with open(self.log_path, "wb") as log:
            self.process = subprocess.Popen(args, stdout=log, stderr=log)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            try:
                with open(port_file) as f:
                    text = f.read().strip()
                if text:
                    self.port = int(text)
                    return self
            except (OSError, ValueError):
                pass
            if self.process.poll() is not None:
                raise RuntimeError(f"engramd exited early: {self.log()}")
            time.sleep(0.01)
        self.stop()
        raise RuntimeError(f"engramd did not start: {self.log()}")

    def log(self) -> str:
        try:
            with open(self.log_path, errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.process = None

    def __enter__(self) -> "Engramd":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
        if self._own_dir:
            shutil.rmtree(self.dir, ignore_errors=True)


# ---- seeded synthetic object views (metres, z up, on the table z = 0) ----


def box(dx: float, dy: float, dz: float, n: int,
        rng: random.Random) -> List[List[float]]:
    """Points on the surface of a box standing on z = 0."""
    areas = [dy * dz, dy * dz, dx * dz, dx * dz, dx * dy, dx * dy]
    out = []
    for _ in range(n):
        f = rng.choices(range(6), weights=areas)[0]
        u, v = rng.random(), rng.random()
        if f < 2:
            p = [dx / 2 * (1 if f == 0 else -1), (u - .5) * dy, v * dz]
        elif f < 4:
            p = [(u - .5) * dx, dy / 2 * (1 if f == 2 else -1), v * dz]
        else:
            p = [(u - .5) * dx, (v - .5) * dy, dz if f == 4 else 0.0]
        out.append(p)
    return out


def can(r: float, h: float, n: int, rng: random.Random) -> List[List[float]]:
    """Points on the side of an upright cylinder."""
    out = []
    for _ in range(n):
        a, z = rng.random() * 2 * math.pi, rng.random() * h
        out.append([r * math.cos(a), r * math.sin(a), z])
    return out


def moved(points: List[List[float]], yaw: float,
          shift: Sequence[float]) -> List[List[float]]:
    """Turned by ``yaw`` about z and moved by ``shift``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return [[c * x - s * y + shift[0], s * x + c * y + shift[1], z + shift[2]]
            for x, y, z in points]


def view(kind: str, seed: int, n: int = 600) -> List[List[float]]:
    """A seeded view of a ``box`` or a ``can``, turned and moved."""
    rng = random.Random(seed)
    pts = box(.16, .06, .22, n, rng) if kind == "box" else can(
        .033, .12, n, rng)
    return moved(pts, rng.uniform(0, 2 * math.pi),
                 [rng.uniform(-.2, .2), rng.uniform(.3, .6), 0.0])


# The grasp block of clients/curl/walkthrough.sh: 6 x 6 x 12 cm, and a side
# grasp 9 cm in front of its +x face approaching along -x.
SIDE_GRASP = ((0.12, 0.0, 0.06), (0.0, -0.7071068, 0.0, 0.7071068))


def grasp_block(seed: int = 7, n: int = 3000) -> List[List[float]]:
    return box(.06, .06, .12, n, random.Random(seed))


def write_ascii_pcd(path: str, points: Sequence[Sequence[float]]) -> None:
    """A minimal ascii PCD file (x y z float)."""
    with open(path, "w") as f:
        f.write("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
                "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                f"WIDTH {len(points)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                f"POINTS {len(points)}\nDATA ascii\n")
        for p in points:
            f.write(f"{p[0]:.9g} {p[1]:.9g} {p[2]:.9g}\n")


# ---- reading the scenes of `engram datagen --mode scenes` ----


def lzf_decompress(data: bytes, size: int) -> bytes:
    """LZF (liblzf), the compression of PCD's binary_compressed."""
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        ctrl = data[i]
        i += 1
        if ctrl < 32:
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
            continue
        length = ctrl >> 5
        if length == 7:
            length += data[i]
            i += 1
        ref = len(out) - ((ctrl & 0x1f) << 8) - data[i] - 1
        i += 1
        length += 2
        if ref + length <= len(out):
            out += out[ref:ref + length]
        else:
            for k in range(length):
                out.append(out[ref + k])
    if len(out) != size:
        raise ValueError(f"lzf: {len(out)} bytes, expected {size}")
    return bytes(out)


def read_scene_pcd(path: str):
    """(xyz32 bytes with NaN kept, labels, width, height) of a PCD file
    that `engram datagen --mode scenes` wrote (binary_compressed, float x y
    z and a uint32 label among its fields)."""
    import array
    import struct
    with open(path, "rb") as f:
        raw = f.read()
    header = {}
    offset = 0
    while True:
        end = raw.index(b"\n", offset)
        line = raw[offset:end].decode("ascii").strip()
        offset = end + 1
        if line.startswith("#") or not line:
            continue
        key, _, value = line.partition(" ")
        header[key] = value.split()
        if key == "DATA":
            break
    if header["DATA"] != ["binary_compressed"]:
        raise ValueError(f"{path}: DATA {header['DATA']}")
    fields = header["FIELDS"]
    sizes = [int(s) for s in header["SIZE"]]
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
    width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
    n = width * height
    compressed, size = struct.unpack_from("<II", raw, offset)
    body = lzf_decompress(raw[offset + 8:offset + 8 + compressed], size)
    columns = {}
    start = 0
    for name, s, c in zip(fields, sizes, counts):
        columns[name] = body[start:start + s * c * n]
        start += s * c * n
    xyz = array.array("f", [0.0]) * (3 * n)
    for k, name in enumerate("xyz"):
        xyz[k::3] = array.array("f", columns[name])
    labels = array.array("I", columns["label"]) if "label" in columns else None
    return xyz.tobytes(), labels, width, height
