#!/usr/bin/env bash
# Every file lsvdag-convert writes is a pure function of its input and
# options. This converts the sample mesh and the golden files in every output
# form and compares each result's SHA-256 with tests/data/expected-outputs.txt,
# made by an earlier build: a change in any byte of any output fails here.
# (.vdb files hold a random UUID at bytes 21..56, which is zeroed first; .nvdb
# files hold nothing random and are compared whole.)
#
#   outputs_unchanged.sh CONVERT SOURCE_DIR WORK_DIR [--update]
#
# --update rewrites the expected list from CONVERT: only after a deliberate
# change of an output, with the reason in the commit message.
set -euo pipefail
convert=$1 src=$2 work=$3 update=${4:-}
expected="$src/tests/data/expected-outputs.txt"
rm -rf "$work" && mkdir -p "$work"
mesh="$src/tests/data/sample-knot.drc"
golden="$src/format-spec/golden/v1.0"

# name|arguments after the input (the output path is appended)
cases=(
  "knot-l7.lsvdag|$mesh|-l 7"
  "knot-l8.lsvdag|$mesh|-l 8"
  "knot-l8-lossy.lsvdag|$mesh|-l 8 --lossy --method paper"
  "knot-l8-rd.lsvdag|$mesh|-l 8 --lossy"
  "knot-l8-rd-loose0.lsvdag|$mesh|-l 8 --lossy --loose-topology 0 --min-gain 1.5"
  "knot-l8-rd-loose2.lsvdag|$mesh|-l 8 --lossy --loose-topology 2 --max-refcount 1"
  "knot-l8-rd-budget.lsvdag|$mesh|-l 8 --lossy --max-error 2%"
  "knot-l8-rd-bytes.lsvdag|$mesh|-l 8 --lossy --max-bytes 120K --encoding symmetric-cross --transforms none"
  "knot-l8-rd-bytes-transforms.lsvdag|$mesh|-l 8 --lossy --max-bytes 120K --encoding symmetric-cross"
  "knot-l8-rd-reflections.lsvdag|$mesh|-l 8 --lossy --transforms reflections --max-error 1%"
  "knot-l8-zstd.lsvdag|$mesh|-l 8 --zstd"
  "knot-l7-budget.lsvdag|$mesh|-l 7 --lossy --method paper --max-error 1%"
  "knot-l7-strict.lsvdag|$mesh|-l 7 --lossy --method paper --strict --diff-factor 2 --max-refcount 2"
  "knot-l8-lod2.lsvdag|$mesh|-l 8 --lod 2"
  "knot-l7.svdag|$mesh|-l 7"
  "knot-l6.vdb|$mesh|-l 6 --vdb-type mask"
  "knot-l6-bool.vdb|$mesh|-l 6"
  "knot-l6.nvdb|$mesh|-l 6"
  "knot-l6-mask.nvdb|$mesh|-l 6 --nvdb-type mask"
  "knot-l8-lod2.nvdb|$mesh|-l 8 --lod 2"
  "knot-l8-compact.lsvdag|$mesh|-l 8 --encoding compact"
  "knot-l8-symmetric.lsvdag|$mesh|-l 8 --encoding symmetric"
  "knot-l8-symmetric-lossy-zstd.lsvdag|$mesh|-l 8 --lossy --method paper --encoding symmetric --zstd"
  "knot-l8-compact-cross.lsvdag|$mesh|-l 8 --encoding compact-cross"
  "knot-l8-symmetric-cross.lsvdag|$mesh|-l 8 --encoding symmetric-cross"
  "knot-l8-symmetric-cross-lossy-zstd.lsvdag|$mesh|-l 8 --lossy --method paper --encoding symmetric-cross --zstd"
  "knot-l8-symmetric-cross-rd-zstd.lsvdag|$mesh|-l 8 --lossy --encoding symmetric-cross --zstd --transforms none"
  "knot-l8-symmetric-cross-transforms-zstd.lsvdag|$mesh|-l 8 --lossy --encoding symmetric-cross --zstd"
  "knot-l7.esvdag|$mesh|-l 7"
  "knot-l7.ssvdag|$mesh|-l 7"
)
for f in "$golden"/*.lsvdag; do
  b=$(basename "$f" .lsvdag)
  cases+=("$b.lsvdag|$f|" "$b.svdag|$f|" "$b-lossy.lsvdag|$f|--lossy --method paper"
          "$b-rd.lsvdag|$f|--lossy" "$b.vdb|$f|" "$b.nvdb|$f|")
done
# Round trips through the other formats come back to the same .lsvdag.
cases+=("knot-l7-via-svdag.lsvdag|@knot-l7.svdag|" "knot-l6-via-vdb.lsvdag|@knot-l6.vdb|")
cases+=("knot-l8-via-symmetric.lsvdag|@knot-l8-symmetric.lsvdag|"
        "knot-l8-via-symmetric-cross.lsvdag|@knot-l8-symmetric-cross.lsvdag|"
        "knot-l7-via-ssvdag.lsvdag|@knot-l7.ssvdag|" "knot-l7-via-esvdag.lsvdag|@knot-l7.esvdag|")

digest() {
  case "$1" in
    *.vdb) { head -c 21 "$1"; head -c 36 /dev/zero; tail -c +58 "$1"; } | sha256sum | cut -d' ' -f1 ;;
    *) sha256sum "$1" | cut -d' ' -f1 ;;
  esac
}

actual="$work/actual.txt"
: >"$actual"
for c in "${cases[@]}"; do
  IFS='|' read -r name input args <<<"$c"
  [ "${input:0:1}" = "@" ] && input="$work/${input:1}"
  # shellcheck disable=SC2086
  if ! "$convert" "$input" "$work/$name" -q -f $args 2>"$work/$name.err"; then
    echo "FAILED: lsvdag-convert $input $name $args"; cat "$work/$name.err"; exit 1
  fi
  echo "$(digest "$work/$name") $name" >>"$actual"
done

if [ "$update" = "--update" ]; then
  { echo "# SHA-256 of every output of tests/apps/outputs_unchanged.sh (.vdb with its UUID zeroed)."
    cat "$actual"; } >"$expected"
  echo "wrote $expected"; exit 0
fi
if diff <(grep -v '^#' "$expected") "$actual"; then
  echo "$(wc -l <"$actual") outputs byte-identical to tests/data/expected-outputs.txt"
else
  echo "outputs differ from tests/data/expected-outputs.txt (< expected, > now)"; exit 1
fi
