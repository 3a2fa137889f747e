#!/usr/bin/env python3
"""clear_table: grasp the nearest object until the table is empty.

    export ENGRAM_URL=http://127.0.0.1:8080 ENGRAM_TOKEN=<teacher token>
    python3 clear_table.py --robot r1 --objects 3 --seed 1

The paper's clear_table demonstration (Kasaei et al., ICRA 2019) as a
client loop. The world is simulated by the data generator: each scene is
`engram datagen --mode scenes` of one table layout, rendered again with
``--remove`` for the objects the robot has taken away, so the next scene
lacks exactly the object that was grasped.

1. The robot posts the first scene (POST /v1/robots/{robot}/scenes); a
   teacher names each tracked object by its TrackID (its category from the
   generator's ground truth), teaches its affordance and demonstrates one
   top-down grasp on it (kinesthetic teaching: a pose above the box
   centre, approaching down the table normal).
2. Loop: read the world model (GET /v1/robots/{robot}/objects), keep the
   objects seen in the latest frame (``missed == 0``; a removed object's
   track lingers a few frames before it ends), pick the nearest to the
   camera (the robot), plan a grasp for it by TrackID
   (POST .../objects/{track_id}/grasps/plan), "execute" it: the object
   under the planned grasp leaves the table, and the robot posts the next
   scene.
3. The table is empty when the latest scene shows no object.

Prints each step. Exit code 0 when the table was cleared, 1 when the server
refused or a plan found no grasp, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from typing import Any, Dict, List, Optional, Sequence

from engram_client import Client, Cloud, EngramError, Pose

# Categories detection segments as one object each on generated scenes
# (docs/scenes.md: mugs and capped bottles may be split).
CATEGORIES = "can,cereal_box,jar"
AFFORDANCE = "top_grasp"


def norm(v: Sequence[float]) -> float:
    return math.sqrt(sum(x * x for x in v))


class GeneratedWorld:
    """A table-top world rendered by `engram datagen`: one layout (seed),
    objects taken away one at a time."""

    def __init__(self, engram: str, seed: int, objects: int,
                 workdir: str) -> None:
        self.engram, self.seed, self.objects = engram, seed, objects
        self.workdir = workdir
        self.removed: List[int] = []
        self.step = 0
        self.truth: Dict[str, Any] = {}
        self.pcd = ""

    def render(self) -> None:
        """Writes the current scene (the layout without the removed
        objects) and reads its ground truth."""
        out = os.path.join(self.workdir, f"step_{self.step}")
        args = [self.engram, "datagen", out, "--mode", "scenes", "--scenes",
                "1", "--objects", f"{self.objects},{self.objects}",
                "--categories", CATEGORIES, "--seed", str(self.seed)]
        if self.removed:
            args += ["--remove", ",".join(str(k) for k in self.removed)]
        run = subprocess.run(args, capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(f"engram datagen failed: {run.stderr.strip()}")
        self.pcd = os.path.join(out, "scene_1.pcd")
        with open(os.path.join(out, "scene_1.json")) as f:
            self.truth = json.load(f)
        self.step += 1

    @property
    def table_normal(self) -> List[float]:
        return self.truth["table_normal"]

    def on_table(self) -> List[Dict[str, Any]]:
        """The objects still there: label index k, category, affordance and
        the box centre in the camera frame."""
        out = []
        for o in self.truth["objects"]:
            m = o["X_CO"]  # row-major 4x4, camera <- object
            lo, hi = o["object_bounds_O"]["min"], o["object_bounds_O"]["max"]
            c = [(a + b) / 2 for a, b in zip(lo, hi)]
            centre = [m[4 * r] * c[0] + m[4 * r + 1] * c[1] +
                      m[4 * r + 2] * c[2] + m[4 * r + 3] for r in range(3)]
            out.append({"index": (o["label"] - 20) // 10,
                        "category": o["category"],
                        "affordance": o["affordance"], "centre": centre})
        return out

    def nearest_object(self, point: Sequence[float]) -> Dict[str, Any]:
        return min(self.on_table(),
                   key=lambda o: norm([a - b for a, b in
                                       zip(o["centre"], point)]))

    def take_away(self, point: Sequence[float]) -> Dict[str, Any]:
        """The gripper closed at ``point``: the object there leaves."""
        taken = self.nearest_object(point)
        self.removed.append(taken["index"])
        self.render()
        return taken


def seen(world_model: Dict[str, Any]) -> List[Dict[str, Any]]:
    """The objects of the world model seen in its latest frame."""
    return [o for o in world_model["objects"] if o["missed"] == 0]


def top_down_grasp(obj: Dict[str, Any], normal: Sequence[float]) -> Pose:
    """The teacher's demonstration: 6 cm above the top of the object's box,
    approaching down the table normal."""
    c = obj["box"]["center"]
    half = 0.5 * max(obj["box"]["dimensions"])
    return Pose.approaching([c[i] + (half + 0.06) * normal[i]
                             for i in range(3)], [-v for v in normal])


def fmt(v: Sequence[float]) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"


def clear_table(engram: Client, world: GeneratedWorld, robot: str,
                max_steps: int) -> int:
    world.render()
    first = engram.post_scene(robot, Cloud.from_pcd(world.pcd, "camera"),
                              table_normal=world.table_normal)
    if first["table"] is None:
        print("clear_table: the first scene shows no table", file=sys.stderr)
        return 1
    normal = first["table"]["normal"]
    print(f"scene {first['frame']}: {len(first['objects'])} objects on the "
          f"table (the generator placed {len(world.on_table())}; detection "
          "may split one in two, and both parts leave with it)")
    # The teacher: name, affordance and one demonstrated grasp per object.
    for o in sorted(first["objects"], key=lambda o: o["track_id"]):
        truth = world.nearest_object(o["box"]["center"])
        engram.teach_track(robot, o["track_id"], truth["category"])
        engram.teach_track_affordance(robot, o["track_id"], AFFORDANCE)
        taught = engram.teach_track_grasp(robot, o["track_id"],
                                          top_down_grasp(o, normal),
                                          AFFORDANCE)
        print(f"  taught track {o['track_id']}: {truth['category']}, "
              f"{AFFORDANCE} (grasp template {taught['template_id']})")
    for step in range(1, max_steps + 1):
        objects = seen(engram.objects(robot))
        if not objects:
            print(f"table clear after {step - 1} grasps")
            return 0
        target = min(objects, key=lambda o: norm(o["box"]["center"]))
        plan = engram.plan_track_grasp(robot, target["track_id"])
        category = target["category"] or "?"
        confidence = target["confidence"] or 0.0
        if not plan["found"]:
            print(f"step {step}: no grasp for track {target['track_id']} "
                  f"({category}): {plan['reason']}", file=sys.stderr)
            return 1
        pose = plan["grasp"]["pose"]
        print(f"step {step}: {len(objects)} on the table; nearest is track "
              f"{target['track_id']} ({category}, {confidence:.2f}) at "
              f"{fmt(target['box']['center'])}, "
              f"{norm(target['box']['center']):.2f} m; grasp at "
              f"{fmt(pose['position'])} ({plan['affordance']['name']}, "
              f"template {plan['grasp']['template_id']})")
        taken = world.take_away(plan["grasp"]["key_point"])
        after = engram.post_scene(robot, Cloud.from_pcd(world.pcd, "camera"),
                                  table_normal=world.table_normal)
        left = [o["track_id"] for o in after["objects"]]
        print(f"  removed the {taken['category']}; scene {after['frame']} "
              f"shows tracks {left}")
        if target["track_id"] in left:
            print(f"step {step}: track {target['track_id']} is still on the "
                  "table: the grasp took another object", file=sys.stderr)
            return 1
    print(f"the table is not clear after {max_steps} steps", file=sys.stderr)
    return 1


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="clear_table_robot")
    parser.add_argument("--objects", type=int, default=3,
                        help="objects on the table (1..6)")
    parser.add_argument("--seed", type=int, default=1,
                        help="the generated layout")
    parser.add_argument("--engram", default=os.environ.get("ENGRAM",
                                                           "engram"),
                        help="the engram CLI (for `engram datagen`)")
    parser.add_argument("--url", default=os.environ.get(
        "ENGRAM_URL", "http://127.0.0.1:8080"))
    parser.add_argument("--token", default=os.environ.get("ENGRAM_TOKEN"))
    parser.add_argument("--timeout", type=float, default=30.0,
                        help="seconds to wait for each answer")
    args = parser.parse_args(argv)
    if not 1 <= args.objects <= 6:
        parser.error("--objects must be 1..6")
    if not args.timeout > 0:
        parser.error("--timeout must be positive")
    if shutil.which(args.engram) is None:
        parser.error(f"--engram: {args.engram} is not an executable")
    workdir = tempfile.mkdtemp(prefix="engram_clear_table_")
    try:
        world = GeneratedWorld(args.engram, args.seed, args.objects, workdir)
        with Client(args.url, args.token, timeout=args.timeout) as engram:
            return clear_table(engram, world, args.robot, 2 * args.objects)
    except EngramError as e:
        print(f"clear_table: {e}", file=sys.stderr)
        return 1
    except RuntimeError as e:
        print(f"clear_table: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
