#!/usr/bin/env bash
# Runs libFuzzer targets (tests/fuzz, built by .ci/fuzz into build/fuzz:
# clang, AddressSanitizer + UndefinedBehaviorSanitizer, the library
# instrumented too) for SECONDS of CPU time each, JOBS at a time, on their seed corpus, and
# prints a Markdown table: executions, CPU seconds, coverage edges and features
# at the end, corpus size, and crashes (crash, leak, timeout and out-of-memory
# inputs, left in build/fuzz/campaign/findings; the slow units libFuzzer also
# leaves there, inputs that took over 10 s of wall time, are listed below the
# table with their time when run again alone: under nice, a busy machine makes
# any input slow).
#   tests/reliability/fuzz_campaign.sh SECONDS [JOBS [TARGET...]]
# TARGETs are names such as lsvdag_decode (all targets when none is given). The
# binaries are copied into build/fuzz/campaign/bin first, so the fuzzers can be
# rebuilt while a campaign runs. Each target's log stays in
# build/fuzz/campaign/NAME.log; a campaign may be run in parts, and
# `fuzz_campaign.sh --table` prints the table of every target run so far.
# `fuzz_campaign.sh --resume SECONDS JOBS TARGET...` goes on with targets whose
# run was stopped (the machine went down): their corpus, log and CPU seconds
# so far are kept, and they run until SECONDS of CPU time in all.
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
out="$root/build/fuzz/campaign"

table() {
  echo "| target | CPU seconds asked | executions | exec/CPU s | CPU seconds | coverage edges | features | corpus | crashes |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
  for log in "$out"/*.log; do
    [ -f "$log" ] || continue
    local name execs rate last cov ft corp crashes rc secs cpu
    name=$(basename "$log" .log)
    secs=$(cat "$out/$name.seconds" 2>/dev/null || echo '?')
    cpu=$(cat "$out/$name.cpu" 2>/dev/null || echo '?')
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' |
      awk '{ s += $1 } END { if (NR) print s }')
    rate=$(awk -v e="${execs:-0}" -v c="$cpu" 'BEGIN { if (c + 0 > 0) printf "%.0f", e / c }')
    last=$(grep -E '^#[0-9]+' "$log" | grep -o 'cov: [0-9]* ft: [0-9]* corp: [0-9]*' | tail -1)
    cov=$(echo "$last" | awk '{print $2}')
    ft=$(echo "$last" | awk '{print $4}')
    corp=$(echo "$last" | awk '{print $6}')
    crashes=$(ls "$out/findings" 2>/dev/null | grep -cE "^$name-(crash|leak|timeout|oom)-" || true)
    rc=$(cat "$out/$name.rc" 2>/dev/null || echo running)
    [ "$rc" != 0 ] && crashes="$crashes (exit $rc)"
    echo "| $name | $secs | ${execs:-?} | ${rate:-?} | $cpu | ${cov:-?} | ${ft:-?} | ${corp:-?} | $crashes |"
  done
  local slow
  for slow in "$out"/findings/*-slow-unit-*; do
    [ -f "$slow" ] || continue
    local target alone
    target=$(basename "$slow" | sed 's/-slow-unit-.*//')
    alone=$(/usr/bin/time -f '%e' -o "$out/slow.time" "$out/bin/lsvdag_fuzz_$target" "$slow" \
      >/dev/null 2>&1 && tail -1 "$out/slow.time")
    echo
    echo "slow unit of $target: $(basename "$slow"), ${alone:-?} s when run again alone"
  done
}

if [ "${1:-}" = "--table" ]; then
  table
  exit 0
fi
resume=0
if [ "${1:-}" = "--resume" ]; then
  resume=1
  shift
fi
seconds=${1:?usage: fuzz_campaign.sh SECONDS [JOBS [TARGET...]] | --table}
jobs=${2:-1}
shift $(($# >= 2 ? 2 : 1))
[ -d build/fuzz/tests/fuzz ] || {
  echo "build the fuzzers first: bash .ci/fuzz (or LSVDAG_FUZZ_SECONDS=1 bash .ci/fuzz)"
  exit 1
}
mkdir -p "$out/findings" "$out/bin"
targets=()
if [ $# -eq 0 ]; then
  for exe in build/fuzz/tests/fuzz/lsvdag_fuzz_*; do targets+=("$(basename "$exe" | sed 's/^lsvdag_fuzz_//')"); done
else
  targets=("$@")
fi
for name in "${targets[@]}"; do
  exe=build/fuzz/tests/fuzz/lsvdag_fuzz_$name
  if [ "$resume" = 1 ] && [ -x "$out/bin/lsvdag_fuzz_$name" ]; then continue; fi  # the same binary
  [ -x "$exe" ] || { echo "no fuzz target $name (looked for $exe)"; exit 2; }
  cp "$exe" "$out/bin/"
done

run_one() {
  local name=$1 corpus
  corpus="$out/corpus/$name"
  local cpu=0 rc=0 left round=0
  if [ "$resume" = 1 ] && [ -f "$out/$name.cpu" ] && [ ! -f "$out/$name.rc" ] && [ -d "$corpus" ]; then
    cpu=$(cat "$out/$name.cpu")
    round=$(grep -c '^=== round' "$out/$name.log")
  else
    rm -rf "$corpus" "$out/$name.rc" "$out/$name.cpu" && mkdir -p "$corpus"
    if [ -d "tests/fuzz/corpus/$name" ]; then cp -r "tests/fuzz/corpus/$name/." "$corpus/"; fi
    if [ -f "tests/fuzz/corpus/$name.dirs" ]; then
      while read -r dir; do
        [ -n "$dir" ] && [ "${dir#\#}" = "$dir" ] && cp -r "$root/$dir/." "$corpus/"
      done <"tests/fuzz/corpus/$name.dirs"
    fi
    : >"$out/$name.log"
  fi
  echo "$seconds" >"$out/$name.seconds"
  # SECONDS of CPU time (user + system, from GNU time), not of wall-clock time:
  # the fuzzer runs in rounds of at most 10 minutes on the corpus it grew so
  # far until its CPU time reaches SECONDS, so other work on the machine (the
  # fuzzers run under nice) takes nothing from its budget.
  while [ "$cpu" -lt "$seconds" ]; do
    left=$((seconds - cpu))
    [ "$left" -gt 600 ] && left=600
    round=$((round + 1))
    echo "=== round $round: $left s, $cpu CPU s so far" >>"$out/$name.log"
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      /usr/bin/time -f '%U %S' -o "$out/$name.time" nice -n 10 \
      "$out/bin/lsvdag_fuzz_$name" -max_total_time="$left" -rss_limit_mb=2048 -timeout=20 \
      -print_final_stats=1 -artifact_prefix="$out/findings/$name-" "$corpus" >>"$out/$name.log" 2>&1
    rc=$?
    cpu=$(awk -v c="$cpu" 'END { printf "%.0f\n", c + $1 + $2 }' "$out/$name.time")
    echo "$cpu" >"$out/$name.cpu"
    [ "$rc" -ne 0 ] && break
  done
  echo "$rc" >"$out/$name.rc"
}
export -f run_one
export root seconds out resume
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one {}'
table
