#!/usr/bin/env bash
# Installs what is missing, builds in Release, and runs engram. Until the
# knowledge server lands this runs the descriptor demo: it writes a
# synthetic view and prints its GOOD descriptor.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh build Release
mkdir -p var
build/tools/engram synth var/demo_mug.pcd --shape mug --seed 1
build/tools/engram describe var/demo_mug.pcd > var/demo_mug.json
echo "GOOD of var/demo_mug.pcd written to var/demo_mug.json:"
python3 - <<'PY'
import json
d = json.load(open("var/demo_mug.json"))
print("  box_dimensions  ", ["%.4f" % v for v in d["box_dimensions"]])
print("  projection_order", d["projection_order"])
print("  descriptor      ", len(d["descriptor"]), "values, sum %.3f" % sum(d["descriptor"]))
PY
if [[ -f ../shared/data/views/good/milk.pcd ]]; then
  echo "and of a real view, ../shared/data/views/good/milk.pcd:"
  build/tools/engram describe ../shared/data/views/good/milk.pcd |
    python3 -c 'import json,sys; d=json.load(sys.stdin); print("  box_dimensions  ", ["%.4f" % v for v in d["box_dimensions"]])'
fi
echo "try: build/tools/engram describe FILE.pcd [--bins N] [--table-normal 0,0,1]"
