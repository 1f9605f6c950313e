#!/usr/bin/env bash
# kill -9 at random moments of lsvdag-convert runs, and what they leave:
#   tests/reliability/kill_campaign.sh CONVERT MESH LEVELS KILLS [SEED]
# For each of four configurations (lossless and --lossy, raw and --zstd),
# with spilling forced (--memory-limit 64M, -j 1), KILLS runs are killed with
# SIGKILL after a random delay within the configuration's full run time. Half
# the runs write over a previous file (--force), half to a new path. After
# each kill the output path must hold either nothing (a new path) or the
# complete previous file, byte for byte, or the complete new output (a run
# that finished first). Leftover temporary and spill files are counted after
# each kill, and must all be gone after one more complete run in the same
# folders. Prints a Markdown table.
set -uo pipefail
convert=${1:?usage: kill_campaign.sh CONVERT MESH LEVELS KILLS [SEED]}
mesh=${2:?}; levels=${3:?}; kills=${4:?}; RANDOM=${5:-15}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
mkdir -p "$work/out" "$work/spill"
echo "| configuration | full run (s) | kills | killed while running | output intact | nothing at a new path | previous file kept | new file complete | kills that left a temporary output, spill files | left after the next complete run |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for extra in "" "--zstd" "--lossy" "--lossy --zstd"; do
  name="lossless${extra:+ $extra}"; [ -n "$extra" ] && [ "${extra#--lossy}" != "$extra" ] && name="${extra}"
  # shellcheck disable=SC2086
  args=(--levels "$levels" -q -f -j 1 --memory-limit 64M --tmpdir "$work/spill" $extra)
  start=$(date +%s.%N)
  "$convert" "$mesh" "$work/reference.lsvdag" "${args[@]}" 2>/dev/null || { echo "reference run failed"; exit 1; }
  full=$(echo "$(date +%s.%N) - $start" | bc)
  printf 'previous contents\n' >"$work/previous"
  running=0 intact=0 none=0 kept=0 complete=0 leftTemp=0 leftSpill=0
  for ((k = 0; k < kills; k++)); do
    out="$work/out/scene.lsvdag"
    if ((k % 2)); then cp "$work/previous" "$out"; else rm -f "$out"; fi
    frac=$((RANDOM % 1000))
    delay=$(echo "scale=3; $frac * $full / 1000" | bc)
    "$convert" "$mesh" "$out" "${args[@]}" 2>/dev/null &
    pid=$!
    sleep "$delay"
    if kill -9 "$pid" 2>/dev/null; then running=$((running + 1)); fi
    wait "$pid" 2>/dev/null
    if [ ! -e "$out" ]; then
      ((k % 2)) || { none=$((none + 1)); intact=$((intact + 1)); }
    elif cmp -s "$out" "$work/previous"; then
      ((k % 2)) && { kept=$((kept + 1)); intact=$((intact + 1)); }
    elif cmp -s "$out" "$work/reference.lsvdag"; then
      complete=$((complete + 1)); intact=$((intact + 1))
    fi
    # What this kill left (the next run removes it once it gets that far).
    temp=$(ls -A "$work/out" | grep -c '\.tmp-'); spill=$(ls -A "$work/spill" | wc -l)
    ((temp > 0)) && leftTemp=$((leftTemp + 1))
    ((spill > 0)) && leftSpill=$((leftSpill + 1))
  done
  # One complete run in the same folders removes what the killed ones left.
  "$convert" "$mesh" "$work/out/scene.lsvdag" "${args[@]}" 2>/dev/null
  after=$(( $(ls -A "$work/out" | grep -c '\.tmp-') + $(ls -A "$work/spill" | wc -l) ))
  echo "| $name | $full | $kills | $running | $intact | $none | $kept | $complete | $leftTemp, $leftSpill | $after |"
  rm -f "$work/out/"* "$work/spill/"*
done
