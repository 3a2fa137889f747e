#!/usr/bin/env python3
"""Batch import of labelled views: prior knowledge for a new knowledge base.

    export ENGRAM_URL=http://127.0.0.1:8080 ENGRAM_TOKEN=<teacher token>
    python3 batch_import.py path/to/dataset/

DATASET has one folder per category, holding the category's ``.pcd`` views
directly or in instance folders: the layout of the Washington RGB-D Object
Dataset and of ``engram datagen``. The views go to POST /v1/import as
bundles of at most ``--batch-mb`` of JSON each (the server computes every
descriptor itself; each bundle is all or nothing), far fewer requests than
one teach per view. Import needs a teacher or admin token. Exit code 0 on success, 1
when the server says no, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Iterator, List, Tuple

from engram_client import Client, Cloud, EngramError


def labelled_views(root: str) -> Iterator[Tuple[str, str]]:
    """``(category, path)`` of every .pcd under ``root``/<category>/,
    sorted."""
    for category in sorted(os.listdir(root)):
        folder = os.path.join(root, category)
        if not os.path.isdir(folder):
            continue
        for sub, dirs, files in os.walk(folder):
            dirs.sort()
            for f in sorted(files):
                if f.lower().endswith(".pcd"):
                    yield category, os.path.join(sub, f)


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", help="one folder per category")
    parser.add_argument("--url", default=os.environ.get(
        "ENGRAM_URL", "http://127.0.0.1:8080"))
    parser.add_argument("--token", default=os.environ.get("ENGRAM_TOKEN"))
    parser.add_argument("--batch-mb", type=float, default=8.0,
                        help="largest bundle, MB of JSON (default 8; the "
                        "server's limit is in GET /v1/info)")
    parser.add_argument("--frame", default="camera")
    args = parser.parse_args(argv)
    if not os.path.isdir(args.dataset):
        parser.error(f"{args.dataset}: not a folder")
    views = list(labelled_views(args.dataset))
    if not views:
        parser.error(f"{args.dataset}: no <category>/.../*.pcd view")

    engram = Client(args.url, args.token, timeout=300)
    try:
        before = engram.info()["counts"]
        out = engram.import_views(
            ((c, Cloud.from_pcd(p, args.frame)) for c, p in views),
            batch_bytes=int(args.batch_mb * 1e6))
        after = engram.info()["counts"]
    except EngramError as e:
        print(f"batch_import: {e.code}: {e.message}", file=sys.stderr)
        return 1
    finally:
        engram.close()
    print(f"imported {out['views']} views of "
          f"{len(set(c for c, _ in views))} categories "
          f"({out['new_categories']} new) in {out['requests']} requests; "
          f"the server now holds {after['views']} views in "
          f"{after['categories']} categories (was {before['views']})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
