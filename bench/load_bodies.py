#!/usr/bin/env python3
"""The request bodies of the HTTP load benchmarks (bench/server_load.sh,
bench/fleet_load.sh), written into the directory given:

  bundle.json            100 categories of 3 seeded synthetic views each
                         (boxes and cylinders, 500 points a view), to import
  recognize_xyz32.json   a 2,000-point object as xyz32
  recognize_points.json  the same object as JSON points
  teach.json             the same object, to teach

Seeded: every run sends the same bytes.
"""
import base64, json, math, random, struct, sys
out = sys.argv[1]
rng = random.Random(2019)
def box(d, n, r):
    dx, dy, dz = d
    areas = [dy * dz] * 2 + [dx * dz] * 2 + [dx * dy] * 2
    pts = []
    for _ in range(n):
        f = r.choices(range(6), weights=areas)[0]
        u, v = r.random(), r.random()
        if f < 2:   p = [dx / 2 * (1 if f == 0 else -1), (u - .5) * dy, v * dz]
        elif f < 4: p = [(u - .5) * dx, dy / 2 * (1 if f == 2 else -1), v * dz]
        else:       p = [(u - .5) * dx, (v - .5) * dy, dz if f == 4 else 0.0]
        pts.append(p)
    return pts
def cyl(rad, h, n, r):
    pts = []
    for _ in range(n):
        a, z = r.random() * 2 * math.pi, r.random() * h
        pts.append([rad * math.cos(a), rad * math.sin(a), z])
    return pts
def facing(pts, yaw):
    # the half seen from a camera at azimuth `yaw`
    ex, ey = math.cos(yaw), math.sin(yaw)
    return [p for p in pts if p[0] * ex + p[1] * ey >= -0.2 * math.hypot(p[0], p[1])]
shapes = []
for k in range(100):
    if k % 2 == 0:
        shapes.append(("box", [rng.uniform(.03, .25), rng.uniform(.03, .25), rng.uniform(.03, .3)]))
    else:
        shapes.append(("cyl", [rng.uniform(.015, .1), rng.uniform(.03, .3)]))
def sample(k, n, seed):
    r = random.Random(seed)
    kind, d = shapes[k]
    pts = box(d, 2 * n, r) if kind == "box" else cyl(d[0], d[1], 2 * n, r)
    v = facing(pts, r.uniform(0, 2 * math.pi))
    while len(v) < n: v += v[: n - len(v)]
    return v[:n]
views = []
for k in range(100):
    for s in range(3):
        views.append({"category": f"cat{k:03d}", "cloud": {"frame": "camera", "points": sample(k, 500, 1000 * k + s)}})
json.dump({"format": "engram-knowledge", "version": 1, "views": views}, open(f"{out}/bundle.json", "w"))
obj = sample(17, 2000, 99)
raw = b"".join(struct.pack("<fff", *p) for p in obj)
json.dump({"cloud": {"frame": "camera", "encoding": "xyz32", "data": base64.b64encode(raw).decode()}}, open(f"{out}/recognize_xyz32.json", "w"))
json.dump({"cloud": {"frame": "camera", "points": obj}}, open(f"{out}/recognize_points.json", "w"))
json.dump({"cloud": {"frame": "camera", "encoding": "xyz32", "data": base64.b64encode(raw).decode()}}, open(f"{out}/teach.json", "w"))
