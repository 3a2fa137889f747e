#!/usr/bin/env bash
# The curl walkthrough of clients/curl/README.md, step by step, against a
# running engramd. tests/clients runs it against a live server.
#
#   ENGRAM_URL=http://127.0.0.1:8080 ENGRAM_TOKEN=<teacher token> \
#     clients/curl/walkthrough.sh
#
# With `engramd --no-auth` (loopback only) ENGRAM_TOKEN may be anything.
set -euo pipefail
URL=${ENGRAM_URL:-http://127.0.0.1:8080}
TOKEN=${ENGRAM_TOKEN:?set ENGRAM_TOKEN to a teacher or admin token}
AUTH="Authorization: Bearer ${TOKEN}"
JSON="Content-Type: application/json"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

step() { printf '\n== %s\n' "$*"; }
post() { curl -fsS -H "$AUTH" -H "$JSON" --data @"$2" "$URL$1"; echo; }
get() { curl -fsS -H "$AUTH" "$URL$1"; echo; }

step "make object clouds (seeded, in metres, z up)"
python3 - "$work" <<'PY'
import json, math, random, sys
out = sys.argv[1]
def box(dx, dy, dz, n, rng):
    pts = []
    areas = [dy * dz, dy * dz, dx * dz, dx * dz, dx * dy, dx * dy]
    for _ in range(n):
        f = rng.choices(range(6), weights=areas)[0]
        u, v = rng.random(), rng.random()
        if f < 2:   p = [dx / 2 * (1 if f == 0 else -1), (u - .5) * dy, v * dz]
        elif f < 4: p = [(u - .5) * dx, dy / 2 * (1 if f == 2 else -1), v * dz]
        else:       p = [(u - .5) * dx, (v - .5) * dy, dz if f == 4 else 0.0]
        pts.append(p)
    return pts
def can(r, h, n, rng):
    pts = []
    for _ in range(n):
        a, z = rng.random() * 2 * math.pi, rng.random() * h
        pts.append([r * math.cos(a), r * math.sin(a), z])
    return pts
def view(pts, yaw, shift):
    c, s = math.cos(yaw), math.sin(yaw)
    return [[c * x - s * y + shift[0], s * x + c * y + shift[1], z] for x, y, z in pts]
def write(name, body):
    json.dump(body, open(f"{out}/{name}.json", "w"))
rng = random.Random(7)
for i in range(3):
    write(f"box{i}", {"cloud": {"frame": "camera", "points": view(box(.16, .06, .22, 600, rng), .3 * i, [0, .4, 0])}})
    write(f"can{i}", {"cloud": {"frame": "camera", "points": view(can(.033, .12, 600, rng), .3 * i, [.1, .5, 0])}})
write("ask_box", {"cloud": {"frame": "camera", "points": view(box(.16, .06, .22, 600, rng), 1.0, [.05, .45, 0])}, "top": 2})
write("fix_can", {"cloud": {"frame": "camera", "points": view(can(.033, .12, 600, rng), 2.0, [.1, .5, 0])}, "correction": True})
block = box(.06, .06, .12, 3000, rng)
write("afford", {"cloud": {"frame": "camera", "points": block}, "table_normal": [0, 0, 1]})
# A side grasp: the gripper 9 cm in front of the +x face, approaching along -x.
write("grasp", {"cloud": {"frame": "camera", "points": block}, "affordance": "side_grasp",
                "pose": {"position": [0.12, 0.0, 0.06], "orientation": [0, -0.7071068, 0, 0.7071068]},
                "table_normal": [0, 0, 1]})
write("plan", {"cloud": {"frame": "camera", "points": view(block, 0.5, [.2, .1, 0])},
               "workspace": {"base": [0, 0, 0], "max_reach": 0.9}})
PY

step "is it up? (no token needed)"
curl -fsS "$URL/healthz"; echo

step "what is this server? (version, GOOD parameters, thresholds, counts)"
get /v1/info

step "teach-category: three views of a box and of a can"
for i in 0 1 2; do
  post /v1/categories/box/views "$work/box$i.json"
  post /v1/categories/can/views "$work/can$i.json"
done

step "ask-category: what is this? (category, top posteriors, affordance)"
post /v1/recognize "$work/ask_box.json"

step "correct-category: that was a can (the view is marked as a correction)"
post /v1/categories/can/views "$work/fix_can.json"

step "the categories and one of them in detail"
get /v1/categories
get /v1/categories/can

step "teach-affordance: this object, standing so, affords a side grasp"
post /v1/affordances/side_grasp/views "$work/afford.json"
get /v1/affordances

step "teach-grasp: here is the end-effector pose that grasps it"
post /v1/grasps "$work/grasp.json"
get /v1/grasps

step "grasp: where should the gripper go for this (moved) object?"
post /v1/grasps/plan "$work/plan.json"

step "the whole knowledge base as one portable bundle"
curl -fsS -H "$AUTH" "$URL/v1/export" -o "$work/bundle.json"
python3 -c 'import json,sys; b=json.load(open(sys.argv[1])); print("bundle:", len(b["views"]), "views,", len(b["affordance_instances"]), "affordance instances,", len(b["grasp_templates"]), "grasp templates")' "$work/bundle.json"

step "errors are JSON and name the field"
curl -sS -H "$AUTH" -H "$JSON" --data '{"cloud":{"points":[[0,0,0]]}}' "$URL/v1/recognize"; echo

step "metrics (Prometheus text)"
get /metrics | grep -E '^engram_knowledge_'

# Scenes need a scene: `engram datagen` renders one (the engram CLI of the
# build, or $ENGRAM). Without it these steps are left out.
engram=${ENGRAM:-$(dirname "$0")/../../build/tools/engram}
if [[ -x "$engram" ]]; then
  step "scenes: robot r1 posts what its camera sees (an organized 640x480 PCD, NaN kept)"
  "$engram" datagen "$work/scene" --mode scenes --scenes 1 --objects 3,3 \
    --categories can,cereal_box,jar --seed 1 > /dev/null 2>&1
  normal=$(python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))["table_normal"]))' "$work/scene/scene_1.json")
  printf '{"cloud": {"frame": "camera", "encoding": "pcd", "data": "%s"}, "table_normal": %s}' \
    "$(base64 -w0 "$work/scene/scene_1.pcd")" "$normal" > "$work/scene.json"
  post /v1/robots/r1/scenes "$work/scene.json" | python3 -c 'import json,sys; a=json.load(sys.stdin); print("frame", a["frame"], "objects:", [(o["track_id"], [round(v, 3) for v in o["box"]["center"]], o["category"]) for o in a["objects"]])'

  step "the world model (what clear_table reads) and the robots"
  get /v1/robots/r1/objects | python3 -c 'import json,sys; a=json.load(sys.stdin); print("world model of", a["robot"], "at frame", a["frame"], "tracks", [o["track_id"] for o in a["objects"]])'
  get /v1/robots

  step "teach by TrackID: track 1 is a cereal_box; then ask about it"
  curl -fsS -H "$AUTH" -H "$JSON" --data '{"category": "cereal_box"}' "$URL/v1/robots/r1/objects/1/category"; echo
  curl -fsS -H "$AUTH" -H "$JSON" --data '{}' "$URL/v1/robots/r1/objects/1/recognize"; echo
fi
