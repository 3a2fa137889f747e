#!/usr/bin/env python3
"""A soak test of engramd: many clients, hostile ones, and SIGKILLs.

    bench/soak.py --engramd build/server/engramd --minutes 12

Starts engramd on a fresh SQLite database in a temporary folder and, for
--minutes, drives it from well-behaved clients (teachers teaching views,
affordances and grasps; askers recognising and planning grasps; robots with
their own bound tokens posting scenes and planning by TrackID; a teacher
teaching by TrackID; an exporter) and hostile ones (a head sent a byte a
second, bodies beyond --max-body-bytes with Content-Length and chunked,
malformed JSON, broken PCD bodies, more connections from one address than
the server allows), while engramd is killed with SIGKILL every 30-90 s (at
random) and restarted on the same database. Each client has its own
loopback address (127.0.1.N, hostile ones 127.0.2.N), since engramd counts
connections per address.

Every write answered 2xx is recorded (its id and the SHA-1 of the cloud
sent); after a last SIGKILL and restart each must be in the knowledge base:
its id in the category's or the grasps' listing and its cloud in
GET /v1/export; then SIGTERM must stop engramd with exit 0. Exits 1 if
an acknowledged write is lost, engramd exited on its own (a crash), any
request got a 5xx other than 503, a connection failed while engramd was up
(a hang shows as one: every socket times out after 60 s), or the SIGTERM
stop failed; 2 on a usage error. Python 3 standard library only; the
hostile clients are in soak_hostile.py beside it.
"""

import argparse
import base64
import collections
import hashlib
import http.client
import json
import math
import os
import random
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

import soak_hostile as hostile

MAX_BODY = 1 << 20  # engramd --max-body-bytes: oversized bodies stay cheap
CATEGORIES = {  # name: (kind, dimensions)
    "box_small": ("box", (0.05, 0.05, 0.08)),
    "box_tall": ("box", (0.06, 0.06, 0.22)),
    "box_flat": ("box", (0.20, 0.14, 0.04)),
    "can_thin": ("can", (0.025, 0.12)),
    "can_wide": ("can", (0.05, 0.10)),
    "ball": ("ball", (0.05,)),
}
SIDE_GRASP = {"position": [0.12, 0.0, 0.06],
              "orientation": [0.0, -0.7071068, 0.0, 0.7071068]}
TOP_GRASP = {"position": [0.0, 0.0, 0.18], "orientation": [1.0, 0.0, 0.0, 0.0]}
ROBOTS = ["r1", "r2", "r3", "r4"]
TOKENS = {name: f"soak-{name}-secret-0001" for name in
          ["admin", "teacher", "reader", "planner"] + ROBOTS}


# ---- synthetic clouds (metres, z up, standing on z = 0) ----

def surface(kind, dims, n, rng):
    """n (point, outward normal) pairs on a shape's surface, no bottom."""
    out = []
    if kind == "box":
        dx, dy, dz = dims
        faces = [(dy * dz, 0), (dy * dz, 1), (dx * dz, 2), (dx * dz, 3),
                 (dx * dy, 4)]
        for _ in range(n):
            f = rng.choices([f for _, f in faces], [a for a, _ in faces])[0]
            u, v = rng.random() - 0.5, rng.random()
            if f < 2:
                s = 1 if f == 0 else -1
                out.append(((s * dx / 2, u * dy, v * dz), (s, 0, 0)))
            elif f < 4:
                s = 1 if f == 2 else -1
                out.append(((u * dx, s * dy / 2, v * dz), (0, s, 0)))
            else:
                out.append(((u * dx, (v - .5) * dy, dz), (0, 0, 1)))
    elif kind == "can":
        r, h = dims
        side, cap = 2 * math.pi * r * h, math.pi * r * r
        for _ in range(n):
            a = rng.random() * 2 * math.pi
            if rng.random() < side / (side + cap):
                out.append(((r * math.cos(a), r * math.sin(a),
                             rng.random() * h), (math.cos(a), math.sin(a), 0)))
            else:
                q = r * math.sqrt(rng.random())
                out.append(((q * math.cos(a), q * math.sin(a), h), (0, 0, 1)))
    else:
        r = dims[0]
        for _ in range(n):
            z = rng.uniform(-1, 1)
            a = rng.random() * 2 * math.pi
            s = math.sqrt(1 - z * z)
            nrm = (s * math.cos(a), s * math.sin(a), z)
            out.append((tuple(r * c + (r if i == 2 else 0)
                              for i, c in enumerate(nrm)), nrm))
    return out


def view(kind, dims, n, rng, viewpoint=None, at=(0, 0, 0), noise=0.001):
    """The part of a shape seen from `viewpoint` (default: a random azimuth),
    turned at random about z and moved to `at`: rows of x, y, z."""
    yaw = rng.random() * 2 * math.pi
    c, s = math.cos(yaw), math.sin(yaw)
    if viewpoint is None:
        az = rng.random() * 2 * math.pi
        viewpoint = (at[0] + 2 * math.cos(az), at[1] + 2 * math.sin(az),
                     at[2] + 1.0)
    pts = []
    while len(pts) < n:
        for (x, y, z), (nx, ny, nz) in surface(kind, dims, n, rng):
            p = (c * x - s * y + at[0], s * x + c * y + at[1], z + at[2])
            q = (c * nx - s * ny, s * nx + c * ny, nz)
            if sum(q[i] * (viewpoint[i] - p[i]) for i in range(3)) > 0:
                pts.append([p[i] + rng.gauss(0, noise) for i in range(3)])
    return pts[:n]


def xyz32(rows):
    return b"".join(struct.pack("<fff", *p) for p in rows)


def b64(raw):
    return base64.b64encode(raw).decode()


def ascii_pcd(rows):
    head = ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            f"WIDTH {len(rows)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
            f"POINTS {len(rows)}\nDATA ascii\n")
    return (head + "".join(f"{x:.6f} {y:.6f} {z:.6f}\n"
                           for x, y, z in rows)).encode()


def scene_cloud(rng):
    """A table (z = 0, 1 cm grid) with two or three objects, as seen from
    VIEWPOINT: a base-frame cloud."""
    rows = [[x * 0.01, y * 0.01, rng.gauss(0, 0.001)]
            for x in range(-35, 36) for y in range(-25, 26)]
    slots = rng.sample([(-0.2, 0.0), (0.0, 0.05), (0.2, -0.05), (0.0, -0.12)],
                       rng.choice([2, 3]))
    for x, y in slots:
        name = rng.choice(sorted(CATEGORIES))
        kind, dims = CATEGORIES[name]
        rows += view(kind, dims, 900, rng, VIEWPOINT, (x, y, 0.0))
    return rows


VIEWPOINT = (0.0, -0.8, 0.7)


class Pools:
    """Pre-generated clouds, so that the clients spend their time on HTTP."""

    def __init__(self, seed):
        rng = random.Random(seed)
        self.views = {name: [xyz32(view(k, d, 300, rng)) for _ in range(16)]
                      for name, (k, d) in CATEGORIES.items()}
        self.points = [json.dumps(view(k, d, 300, rng))
                       for k, d in CATEGORIES.values()]
        self.pcds = [b64(ascii_pcd(view(k, d, 300, rng)))
                     for k, d in CATEGORIES.values()]
        self.blocks = [xyz32(view("box", (.06, .06, .12), 1200, rng, (3, 0, .5)))
                       for _ in range(8)]
        self.cans = [xyz32(view("can", (.035, .12), 1200, rng, (0, 0, 3)))
                     for _ in range(8)]
        self.scenes = [b64(xyz32(scene_cloud(rng))) for _ in range(12)]
        self.seq = 0
        self.lock = threading.Lock()

    def unique(self, raw):
        """`raw` with its first point moved by a unique few micrometres, so
        that every taught cloud is told apart in the export."""
        with self.lock:
            self.seq += 1
            k = self.seq
        x, y, z = struct.unpack_from("<fff", raw)
        first = struct.pack("<fff", x + 1e-6 * (k % 4096),
                            y + 1e-6 * (k // 4096 % 4096), z)
        return first + raw[12:]


def cloud(raw, frame="camera"):
    return {"frame": frame, "encoding": "xyz32", "data": b64(raw)}


# ---- the server, its restarts and its memory ----

class Server:
    """engramd on one database; `gen` counts starts, `up` says whether the
    current one listens."""

    def __init__(self, args, work):
        self.args, self.work = args, work
        self.lock = threading.Lock()
        self.gen, self.up, self.port = 0, False, None
        self.proc, self.killing = None, False
        self.starts, self.kills, self.crashes = 0, 0, []
        self.start_seconds, self.down_seconds = [], []
        self.peak_hwm_kb = self.peak_rss_kb = 0
        self.current_rss_kb = 0
        self.tokens = os.path.join(work, "tokens.txt")
        with open(self.tokens, "w") as f:
            f.write("# name role secret [robots]\n")
            f.write(f"ada admin {TOKENS['admin']}\n")
            f.write(f"tom teacher {TOKENS['teacher']}\n")
            f.write(f"viewer reader {TOKENS['reader']}\n")
            f.write(f"planner robot {TOKENS['planner']}\n")
            for r in ROBOTS:
                f.write(f"{r} robot {TOKENS[r]} {r}\n")
        self.log = open(os.path.join(work, "engramd.log"), "ab")

    def start(self):
        t0 = time.monotonic()
        port_file = os.path.join(self.work, f"port.{self.starts}")
        cmd = [self.args.engramd, "--db", os.path.join(self.work, "soak.db"),
               "--tokens", self.tokens, "--listen", "127.0.0.1:0",
               "--port-file", port_file, "--quiet",
               "--max-body-bytes", str(MAX_BODY)] + self.args.server_arg
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                                stderr=self.log)
        while not (os.path.exists(port_file) and os.path.getsize(port_file)):
            if proc.poll() is not None:
                raise RuntimeError(f"engramd exited {proc.returncode} at "
                                   f"start; see {self.log.name}")
            if time.monotonic() - t0 > 120:
                proc.kill()
                raise RuntimeError("engramd did not listen within 120 s")
            time.sleep(0.02)
        time.sleep(0.01)
        with open(port_file) as f:
            port = int(f.read().strip())
        with self.lock:
            self.proc, self.port, self.killing = proc, port, False
            self.gen += 1
            self.up = True
            self.starts += 1
        self.start_seconds.append(time.monotonic() - t0)

    def kill(self, sig=signal.SIGKILL):
        with self.lock:
            self.up, self.killing = False, True
            proc = self.proc
        proc.send_signal(sig)
        return proc.wait()

    def snapshot(self):
        with self.lock:
            return self.gen, self.up, self.port

    def changed_since(self, gen):
        with self.lock:
            return self.gen != gen or not self.up

    def check_crash(self):
        """Restarts engramd when it exited without being killed."""
        with self.lock:
            proc, killing = self.proc, self.killing
        if proc is None or killing or proc.poll() is None:
            return
        with self.lock:
            self.up = False
        self.crashes.append({"at_s": round(time.monotonic() - T0, 1),
                             "returncode": proc.returncode})
        log(f"!! engramd exited on its own: returncode {proc.returncode}")
        self.start()

    def sample_memory(self):
        with self.lock:
            proc = self.proc
        if proc is None:
            return
        try:
            with open(f"/proc/{proc.pid}/status") as f:
                fields = dict(line.split(":", 1) for line in f if ":" in line)
            hwm = int(fields["VmHWM"].split()[0])
            rss = int(fields["VmRSS"].split()[0])
        except (OSError, KeyError, ValueError):
            return
        self.peak_hwm_kb = max(self.peak_hwm_kb, hwm)
        self.peak_rss_kb = max(self.peak_rss_kb, rss)
        self.current_rss_kb = rss


# ---- what happened ----

class Stats:
    def __init__(self):
        self.lock = threading.Lock()
        self.status = collections.defaultdict(collections.Counter)
        self.errors = collections.Counter()
        self.conn_detail = collections.Counter()
        self.latency = collections.defaultdict(list)
        self.unexpected = []  # (kind, status, body) of answers not expected
        self.acked = []  # dicts: kind, id, name, sha1
        self.hostile = collections.defaultdict(collections.Counter)

    def answer(self, kind, status, seconds):
        with self.lock:
            self.status[kind][status] += 1
            lat = self.latency[kind]
            if len(lat) < 200000:
                lat.append(seconds)

    def error(self, what, detail=None):
        with self.lock:
            self.errors[what] += 1
            if detail:
                self.conn_detail[detail] += 1

    def note_unexpected(self, kind, status, body):
        with self.lock:
            if len(self.unexpected) < 50:
                self.unexpected.append((kind, status, body[:300]))

    def ack(self, **record):
        with self.lock:
            self.acked.append(record)

    def outcome(self, kind, what):
        with self.lock:
            self.hostile[kind][what] += 1

    def totals(self):
        with self.lock:
            by = collections.Counter()
            for counts in self.status.values():
                for code, n in counts.items():
                    by[code // 100] += n
            return by, dict(self.errors), len(self.acked)


T0 = time.monotonic()


def log(msg):
    print(f"[{time.monotonic() - T0:6.0f}s] {msg}", flush=True)


class Http:
    """One keep-alive connection from one loopback address, reopened after
    a restart or after being idle (engramd closes idle ones after 2 s)."""

    def __init__(self, server, stats, stop, address, token):
        self.server, self.stats, self.stop = server, stats, stop
        self.address, self.token = address, token
        self.conn, self.conn_gen, self.last = None, None, 0.0

    def close(self):
        if self.conn is not None:
            self.conn.close()
        self.conn = None

    def call(self, kind, method, path, body=None, token=None, ok=(200, 201),
             content_type="application/json"):
        """(status, parsed JSON or raw bytes) or None on a connection error,
        which is counted as "down" when engramd was killed meanwhile."""
        gen, up, port = self.server.snapshot()
        if self.conn is not None and (self.conn_gen != gen or
                                      time.monotonic() - self.last > 1.0):
            self.close()
        headers = {"Authorization": "Bearer " + (token or self.token)}
        if body is not None:
            if not isinstance(body, bytes):
                body = json.dumps(body).encode()
            headers["Content-Type"] = content_type
        for attempt in range(2):
            reused = self.conn is not None
            if not reused:
                self.conn = http.client.HTTPConnection(
                    "127.0.0.1", port, timeout=60,
                    source_address=(self.address, 0))
                self.conn_gen = gen
            t = time.monotonic()
            try:
                self.conn.request(method, path, body=body, headers=headers)
                resp = self.conn.getresponse()
                data = resp.read()
            except (OSError, http.client.HTTPException) as e:
                self.close()
                if self.server.changed_since(gen):
                    self.stats.error("down")
                    self.stop.wait(random.uniform(0.2, 0.5))
                    return None
                if reused and attempt == 0 and isinstance(
                        e, (http.client.RemoteDisconnected,
                            ConnectionResetError, BrokenPipeError)):
                    self.stats.error("stale_keepalive_retried")
                    continue
                self.stats.error("connection", f"{kind}: {type(e).__name__}")
                self.stop.wait(0.2)
                return None
            self.last = time.monotonic()
            self.stats.answer(kind, resp.status, self.last - t)
            if resp.will_close:
                self.close()
            if resp.status not in ok:
                self.stats.note_unexpected(kind, resp.status,
                                           data.decode("utf-8", "replace"))
            if resp.status == 503:
                self.stop.wait(min(float(resp.getheader("Retry-After") or 1),
                                   1.0))
            try:
                return resp.status, json.loads(data) if data else None
            except ValueError:
                return resp.status, data
        return None


# ---- well-behaved clients ----

def teacher(h, pools, stats, stop, rng):
    while not stop.is_set():
        r = rng.random()
        if r < 0.75:
            name = rng.choice(sorted(CATEGORIES))
            raw = pools.unique(rng.choice(pools.views[name]))
            correction = rng.random() < 0.1
            got = h.call("teach_view", "POST", f"/v1/categories/{name}/views",
                         {"cloud": cloud(raw), "correction": correction},
                         ok=(201,))
            if got and got[0] == 201:
                stats.ack(kind="view", id=got[1]["view_id"], name=name,
                          sha1=hashlib.sha1(raw).hexdigest())
        elif r < 0.87:
            block = rng.random() < 0.5
            name = "side_grasp" if block else "top_grasp"
            raw = pools.unique(rng.choice(pools.blocks if block else pools.cans))
            got = h.call("teach_affordance", "POST",
                         f"/v1/affordances/{name}/views",
                         {"cloud": cloud(raw), "table_normal": [0, 0, 1]},
                         ok=(201,))
            if got and got[0] == 201:
                stats.ack(kind="affordance", id=got[1]["instance_id"],
                          name=name, sha1=hashlib.sha1(raw).hexdigest())
        elif r < 0.93:
            block = rng.random() < 0.5
            name = "side_grasp" if block else "top_grasp"
            raw = pools.unique(rng.choice(pools.blocks if block else pools.cans))
            got = h.call("teach_grasp", "POST", "/v1/grasps",
                         {"cloud": cloud(raw), "affordance": name,
                          "pose": SIDE_GRASP if block else TOP_GRASP,
                          "table_normal": [0, 0, 1]}, ok=(201,))
            if got and got[0] == 201:
                stats.ack(kind="grasp", id=got[1]["template_id"], name=name,
                          sha1=hashlib.sha1(raw).hexdigest())
        else:
            name = rng.choice(sorted(CATEGORIES))
            h.call("category_views", "GET",
                   f"/v1/categories/{name}/views?limit=3&points=500",
                   ok=(200, 404))
        stop.wait(rng.uniform(0, 0.05))


def asker(h, pools, stats, stop, rng):
    while not stop.is_set():
        r = rng.random()
        if r < 0.45:
            name = rng.choice(sorted(CATEGORIES))
            h.call("recognize", "POST", "/v1/recognize",
                   {"cloud": cloud(rng.choice(pools.views[name])), "top": 3})
        elif r < 0.55:
            body = ('{"cloud": {"frame": "camera", "points": %s}}'
                    % rng.choice(pools.points)).encode()
            h.call("recognize_json", "POST", "/v1/recognize", body)
        elif r < 0.65:
            h.call("recognize_pcd", "POST", "/v1/recognize",
                   {"cloud": {"frame": "camera", "encoding": "pcd",
                              "data": rng.choice(pools.pcds)}})
        elif r < 0.85:
            raw = rng.choice(pools.blocks + pools.cans)
            h.call("plan_grasp", "POST", "/v1/grasps/plan",
                   {"cloud": cloud(raw), "table_normal": [0, 0, 1],
                    "workspace": {"base": [0, 0, 0], "max_reach": 5.0}},
                   token=TOKENS["planner"])
        else:
            path = rng.choice(["/v1/categories", "/v1/affordances",
                               "/v1/info", "/v1/robots", "/metrics",
                               "/healthz"])
            h.call("read " + path, "GET", path)
        stop.wait(rng.uniform(0, 0.05))


def robot(h, pools, stats, stop, rng, name):
    while not stop.is_set():
        r = rng.random()
        if r < 0.6:
            h.call("scene", "POST", f"/v1/robots/{name}/scenes",
                   {"cloud": {"frame": "base", "encoding": "xyz32",
                              "data": rng.choice(pools.scenes)},
                    "viewpoint": list(VIEWPOINT), "table_normal": [0, 0, 1]},
                   ok=(200, 404))
        elif r < 0.8:
            got = h.call("objects", "GET", f"/v1/robots/{name}/objects",
                         ok=(200, 404))
            if got and got[0] == 200 and got[1]["objects"]:
                tid = rng.choice(got[1]["objects"])["track_id"]
                h.call("plan_track", "POST",
                       f"/v1/robots/{name}/objects/{tid}/grasps/plan", {},
                       ok=(200, 404))
        elif r < 0.85:
            other = rng.choice([x for x in ROBOTS if x != name])
            h.call("scene_as_other_robot", "POST", f"/v1/robots/{other}/scenes",
                   {"cloud": {"frame": "base", "encoding": "xyz32",
                              "data": pools.scenes[0]},
                    "viewpoint": list(VIEWPOINT)}, ok=(403,))
        else:
            h.call("robot", "GET", f"/v1/robots/{name}", ok=(200, 404))
        stop.wait(rng.uniform(0.05, 0.3))


def track_teacher(h, pools, stats, stop, rng):
    while not stop.is_set():
        name = rng.choice(ROBOTS)
        got = h.call("objects", "GET", f"/v1/robots/{name}/objects",
                     ok=(200, 404))
        if got and got[0] == 200 and got[1]["objects"]:
            tid = rng.choice(got[1]["objects"])["track_id"]
            category = "scene_" + rng.choice(["left", "middle", "right"])
            got = h.call("teach_track", "POST",
                         f"/v1/robots/{name}/objects/{tid}/category",
                         {"category": category}, ok=(201, 404))
            if got and got[0] == 201:
                stats.ack(kind="view", id=got[1]["view_id"], name=category,
                          sha1=None)
        stop.wait(rng.uniform(0.5, 1.5))


def exporter(h, pools, stats, stop, rng):
    while not stop.wait(rng.uniform(15, 30)):
        got = h.call("export", "GET", "/v1/export")
        if got and got[0] == 200:
            stats.outcome("export", "ok")
        h.call("audit", "GET", "/v1/audit?limit=100")


# ---- verification and report ----

def verify(server, stats):
    h = Http(server, stats, threading.Event(), "127.0.1.250",
             TOKENS["teacher"])
    lost = []
    got = h.call("verify export", "GET", "/v1/export")
    if not got or got[0] != 200:
        raise RuntimeError(f"final export failed: {got and got[0]}")
    bundle = got[1]
    stored = collections.Counter()
    for key, kind, field in (("views", "view", "category"),
                             ("affordance_instances", "affordance",
                              "affordance"),
                             ("grasp_templates", "grasp", "affordance")):
        for item in bundle[key]:
            raw = base64.b64decode(item["cloud"]["data"])
            stored[(kind, item[field], hashlib.sha1(raw).hexdigest())] += 1
    view_ids = {}
    for name in {a["name"] for a in stats.acked if a["kind"] == "view"}:
        got = h.call("verify category", "GET", f"/v1/categories/{name}")
        view_ids[name] = ({v["id"] for v in got[1]["view_list"]}
                          if got and got[0] == 200 else set())
    got = h.call("verify grasps", "GET", "/v1/grasps")
    grasp_ids = {g["id"] for g in got[1]["grasps"]}
    wanted = collections.Counter((a["kind"], a["name"], a["sha1"])
                                 for a in stats.acked if a["sha1"])
    for key, n in wanted.items():
        if stored[key] < n:
            lost.append({"kind": key[0], "name": key[1], "sha1": key[2],
                         "acked": n, "exported": stored[key]})
    for a in stats.acked:
        if a["kind"] == "view" and a["id"] not in view_ids[a["name"]]:
            lost.append({"kind": "view id", "name": a["name"], "id": a["id"]})
        if a["kind"] == "grasp" and a["id"] not in grasp_ids:
            lost.append({"kind": "grasp id", "name": a["name"], "id": a["id"]})
    counts = {"views": len(bundle["views"]),
              "affordance_instances": len(bundle["affordance_instances"]),
              "grasp_templates": len(bundle["grasp_templates"])}
    return lost, counts


def percentile(values, q):
    if not values:
        return None
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--engramd", required=True)
    p.add_argument("--minutes", type=float, default=12)
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--teachers", type=int, default=6)
    p.add_argument("--askers", type=int, default=6)
    p.add_argument("--kill-every", default="30,90",
                   help="MIN,MAX seconds between SIGKILLs")
    p.add_argument("--json", help="also write the summary to this file")
    p.add_argument("--keep", action="store_true",
                   help="keep the temporary folder (database, engramd.log)")
    p.add_argument("--server-arg", action="append", default=[],
                   help="one more engramd argument, e.g. "
                   "--server-arg=--threads=16 (repeatable)")
    args = p.parse_args()
    if not os.access(args.engramd, os.X_OK):
        p.error(f"--engramd {args.engramd}: not an executable")
    kill_min, kill_max = (float(v) for v in args.kill_every.split(","))
    rng = random.Random(args.seed)
    work = tempfile.mkdtemp(prefix="engram_soak_")
    log(f"work folder {work}; generating clouds")
    pools = Pools(args.seed)
    server, stats, stop = Server(args, work), Stats(), threading.Event()
    server.start()
    log(f"engramd {server.proc.pid} on port {server.port}; "
        f"{os.cpu_count()} cores; {args.minutes} minutes")

    threads = []

    def spawn(fn, *a):
        t = threading.Thread(target=fn, args=a, daemon=True)
        t.start()
        threads.append(t)

    n = 0

    def client(role, token, *extra):
        nonlocal n
        n += 1
        h = Http(server, stats, stop, f"127.0.1.{n}", token)
        spawn(role, h, pools, stats, stop, random.Random(rng.random()), *extra)

    for _ in range(args.teachers):
        client(teacher, TOKENS["teacher"])
    for i in range(args.askers):
        client(asker, TOKENS["reader"] if i % 2 else TOKENS["planner"])
    for r in ROBOTS:
        client(robot, TOKENS[r], r)
    client(track_teacher, TOKENS["teacher"])
    client(exporter, TOKENS["teacher"])
    client(asker, TOKENS["reader"])
    client(asker, TOKENS["planner"])
    well_behaved = n
    ok_cloud = cloud(pools.views["box_small"][0])
    for i, (fn, *extra) in enumerate([
            (hostile.slow_head, TOKENS), (hostile.slow_head, TOKENS),
            (hostile.oversized, TOKENS, MAX_BODY),
            (hostile.malformed, TOKENS, ok_cloud),
            (hostile.malformed, TOKENS, ok_cloud), (hostile.flood,)]):
        spawn(fn, server, stats, stop, f"127.0.2.{i + 1}",
              random.Random(rng.random()), *extra)
    log(f"{well_behaved} well-behaved clients, 6 hostile")

    end = T0 + args.minutes * 60
    next_kill = time.monotonic() + rng.uniform(kill_min, kill_max)
    next_progress = time.monotonic() + 10
    while time.monotonic() < end:
        time.sleep(0.25)
        server.check_crash()
        server.sample_memory()
        now = time.monotonic()
        if now >= next_kill:
            server.kill()
            server.kills += 1
            down = rng.uniform(0.5, 3.0)
            time.sleep(down)
            t = time.monotonic()
            server.start()
            server.down_seconds.append(time.monotonic() - t + down)
            log(f"SIGKILL #{server.kills}; down {down:.1f} s, listening again "
                f"after {server.start_seconds[-1]:.2f} s (pid "
                f"{server.proc.pid})")
            next_kill = time.monotonic() + rng.uniform(kill_min, kill_max)
        if now >= next_progress:
            by, errors, acked = stats.totals()
            log(f"requests {sum(by.values())} (2xx {by[2]}, 4xx {by[4]}, "
                f"5xx {by[5]}); errors {errors}; restarts {server.kills}; "
                f"crashes {len(server.crashes)}; acked writes {acked}; "
                f"RSS {server.current_rss_kb / 1024:.0f} MB (peak HWM "
                f"{server.peak_hwm_kb / 1024:.0f} MB)")
            next_progress = now + 10
    log("stopping the clients")
    stop.set()
    for t in threads:
        t.join(timeout=60)
    server.check_crash()
    server.sample_memory()
    log("last SIGKILL and restart, then verifying every acknowledged write")
    server.kill()
    server.kills += 1
    server.start()
    lost, stored = verify(server, stats)
    server.sample_memory()
    rc = server.kill(signal.SIGTERM)
    clean_stop = rc == 0

    duration = time.monotonic() - T0
    status = {k: dict(sorted(v.items())) for k, v in sorted(stats.status.items())}
    errors_4xx, errors_5xx = collections.Counter(), collections.Counter()
    for counts in stats.status.values():
        for code, c in counts.items():
            if 400 <= code < 500:
                errors_4xx[code] += c
            elif code >= 500:
                errors_5xx[code] += c
    bad_5xx = sum(n for code, n in errors_5xx.items() if code != 503)
    events = collections.Counter()
    with open(os.path.join(work, "engramd.log"), errors="replace") as f:
        for line in f:
            try:
                events[json.loads(line).get("event", "?")] += 1
            except ValueError:
                events["(not JSON)"] += 1
    acked = collections.Counter(a["kind"] for a in stats.acked)
    summary = {
        "duration_s": round(duration, 1),
        "cores": os.cpu_count(),
        "well_behaved_clients": well_behaved, "hostile_clients": 6,
        "requests": sum(sum(v.values()) for v in stats.status.values()),
        "requests_by_kind_and_status": status,
        "latency_ms_p50_p99": {
            k: [round(1000 * percentile(v, .5), 1),
                round(1000 * percentile(v, .99), 1)]
            for k, v in sorted(stats.latency.items())
            if not k.startswith("hostile")},
        "errors": {"down": stats.errors["down"],
                   "connection_while_up": stats.errors["connection"],
                   "stale_keepalive_retried":
                       stats.errors["stale_keepalive_retried"],
                   "4xx": dict(sorted(errors_4xx.items())),
                   "5xx": dict(sorted(errors_5xx.items()))},
        "connection_errors_while_up": dict(stats.conn_detail),
        "hostile_outcomes": {k: dict(v) for k, v in stats.hostile.items()},
        "unexpected_answers": stats.unexpected[:20],
        "restarts": server.kills, "starts": server.starts,
        "start_to_listening_s_max": round(max(server.start_seconds), 2),
        "down_s_mean": round(sum(server.down_seconds) /
                             max(1, len(server.down_seconds)), 2),
        "peak_vmhwm_mb": round(server.peak_hwm_kb / 1024, 1),
        "peak_vmrss_mb": round(server.peak_rss_kb / 1024, 1),
        "acknowledged_writes": dict(acked), "acknowledged_total":
            len(stats.acked),
        "stored_at_end": stored,
        "lost_writes": len(lost), "lost_detail": lost[:20],
        "crashes": server.crashes, "clean_sigterm_stop": clean_stop,
        "engramd_log_events": dict(events),
        "work_folder": work if args.keep else None,
    }
    print(json.dumps(summary, indent=1))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(summary, f, indent=1)
    rows = [("duration", f"{duration / 60:.1f} min on {os.cpu_count()} cores"),
            ("clients", f"{well_behaved} well-behaved, 6 hostile"),
            ("requests answered", summary["requests"]),
            ("  2xx", sum(c for v in stats.status.values()
                          for k, c in v.items() if k < 300)),
            ("  4xx by code", dict(sorted(errors_4xx.items()))),
            ("  5xx by code", dict(sorted(errors_5xx.items()))),
            ("errors: down", stats.errors["down"]),
            ("errors: connection while up", stats.errors["connection"]),
            ("stale keep-alive, retried", stats.errors["stale_keepalive_retried"]),
            ("SIGKILL restarts", server.kills),
            ("slowest start", f"{max(server.start_seconds):.2f} s"),
            ("peak memory (VmHWM)", f"{summary['peak_vmhwm_mb']} MB"),
            ("acknowledged writes", f"{len(stats.acked)} {dict(acked)}"),
            ("lost writes", len(lost)),
            ("crashes", len(server.crashes)),
            ("5xx other than 503", bad_5xx),
            ("SIGTERM stop exit 0", clean_stop)]
    print()
    for k, v in rows:
        print(f"| {k:<28} | {v} |")
    if not args.keep:
        subprocess.run(["rm", "-rf", work])
    failed = (lost or server.crashes or bad_5xx or not clean_stop or
              stats.errors["connection"])
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
