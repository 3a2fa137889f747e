#!/usr/bin/env python3
"""Teach a category from a folder of PCD views, then ask about other views.

    export ENGRAM_URL=http://127.0.0.1:8080 ENGRAM_TOKEN=<teacher token>
    python3 teach_from_folder.py mug path/to/mug_views/ --ask other_view.pcd

Every ``*.pcd`` file under FOLDER (sorted, so the order is the same on every
machine) is taught as a view of CATEGORY (POST /v1/categories/{c}/views),
sent as the file itself: the server parses it. Each ``--ask`` file is then
recognised. Exit code 0 on success, 1 when the server says no, 2 for bad
arguments; the server's message is printed.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List

from engram_client import Client, EngramError


def pcd_files(folder: str) -> List[str]:
    """Every .pcd file under ``folder``, sorted by path."""
    found = []
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        found += [os.path.join(root, f) for f in sorted(files)
                  if f.lower().endswith(".pcd")]
    return found


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("category", help="the category to teach")
    parser.add_argument("folder", help="folder of .pcd views (searched "
                        "recursively)")
    parser.add_argument("--ask", nargs="*", default=[], metavar="FILE",
                        help="views to recognise afterwards")
    parser.add_argument("--url", default=os.environ.get(
        "ENGRAM_URL", "http://127.0.0.1:8080"))
    parser.add_argument("--token", default=os.environ.get("ENGRAM_TOKEN"))
    parser.add_argument("--frame", default="camera",
                        help="the frame the views are in")
    args = parser.parse_args(argv)

    views = pcd_files(args.folder)
    if not views:
        parser.error(f"{args.folder}: no .pcd file")
    engram = Client(args.url, args.token)
    try:
        for path in views:
            r = engram.teach(args.category, path, frame=args.frame)
            print(f"{path}: view {r['view_id']}; {r['category']} has "
                  f"{r['category_views']} views")
        for path in args.ask:
            answer = engram.recognize(path, frame=args.frame, top=3)
            if "category" not in answer:
                print(f"{path}: no category ({answer.get('reason', '')})")
                continue
            best = answer["scores"][0]
            # "Unknown" for an object of no taught category; confidence is
            # the probability that the answer is right.
            nearest = ("" if answer.get("known", True)
                       else f"nearest {answer['nearest']}, ")
            print(f"{path}: {answer['category']} ({nearest}confidence "
                  f"{answer.get('confidence') or 0:.3f}, posterior "
                  f"{best['posterior']:.3f}); affordance "
                  f"{answer['affordance']['name']}")
    except EngramError as e:
        print(f"teach_from_folder: {e.code}: {e.message}", file=sys.stderr)
        return 1
    finally:
        engram.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
