#!/usr/bin/env bash
# The .vdb files lsvdag-convert exports are read by real OpenVDB clients:
# vdb_print (OpenVDB's own tool) and pyopenvdb (Debian's python3-openvdb).
# usage: vdb_clients.sh LSVDAG-CONVERT LSVDAG-INFO SAMPLE-MESH WORKDIR
set -euo pipefail
convert=$1 info=$2 mesh=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
"$convert" "$mesh" "$work/scene.lsvdag" --levels 7 --quiet
voxels=$("$info" --json "$work/scene.lsvdag" | sed -n 's/.*"voxels": \([0-9]*\).*/\1/p')
[ -n "$voxels" ] && [ "$voxels" -gt 0 ] || { echo "no voxel count from lsvdag-info"; exit 1; }

"$convert" "$work/scene.lsvdag" "$work/mask.vdb" --quiet
"$convert" "$work/scene.lsvdag" "$work/bool.vdb" --vdb-type bool --quiet

for f in mask bool; do
  out=$(vdb_print -l "$work/$f.vdb")
  echo "$out"
  count=$(echo "$out" | sed -n 's/.*Number of active voxels: *\([0-9,]*\).*/\1/p' | tr -d ,)
  if [ "$count" != "$voxels" ]; then
    echo "vdb_print reports $count active voxels in $f.vdb, expected $voxels"
    exit 1
  fi
done
echo "$out" | grep -q "Tree_bool_5_4_3" || { echo "bool.vdb is not a BoolGrid"; exit 1; }

/usr/bin/python3 - "$work/bool.vdb" "$voxels" <<'PY'
import sys
import pyopenvdb
grids, meta = pyopenvdb.readAll(sys.argv[1])
assert len(grids) == 1, grids
g = grids[0]
assert isinstance(g, pyopenvdb.BoolGrid), type(g)
n = g.activeVoxelCount()
assert n == int(sys.argv[2]), (n, sys.argv[2])
print(f"pyopenvdb: {g.name}: BoolGrid with {n} active voxels")
PY
echo "vdb clients read the exports: $voxels voxels"
