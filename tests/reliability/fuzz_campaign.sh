#!/usr/bin/env bash
# Runs every libFuzzer target (tests/fuzz, built by .ci/fuzz into build/fuzz:
# clang, AddressSanitizer + UndefinedBehaviorSanitizer, the library
# instrumented too) for SECONDS each, JOBS at a time, on its seed corpus, and
# prints a Markdown table: executions, coverage edges and features at the
# end, corpus size, and crashes (inputs left in build/fuzz/campaign/findings).
#   tests/reliability/fuzz_campaign.sh SECONDS [JOBS]
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
seconds=${1:?usage: fuzz_campaign.sh SECONDS [JOBS]}
jobs=${2:-1}
out="$root/build/fuzz/campaign"
mkdir -p "$out/findings"
[ -d build/fuzz/tests/fuzz ] || { echo "build the fuzzers first: bash .ci/fuzz (or LSVDAG_FUZZ_SECONDS=1 bash .ci/fuzz)"; exit 1; }

run_one() {
  local exe=$1 name corpus
  name=$(basename "$exe" | sed 's/^lsvdag_fuzz_//')
  corpus="$out/corpus/$name"
  rm -rf "$corpus" && mkdir -p "$corpus"
  if [ -d "tests/fuzz/corpus/$name" ]; then cp -r "tests/fuzz/corpus/$name/." "$corpus/"; fi
  if [ -f "tests/fuzz/corpus/$name.dirs" ]; then
    while read -r dir; do
      [ -n "$dir" ] && [ "${dir#\#}" = "$dir" ] && cp -r "$root/$dir/." "$corpus/"
    done <"tests/fuzz/corpus/$name.dirs"
  fi
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$exe" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
    -artifact_prefix="$out/findings/$name-" "$corpus" >"$out/$name.log" 2>&1
  echo $? >"$out/$name.rc"
}
export -f run_one
export root seconds out
ls build/fuzz/tests/fuzz/lsvdag_fuzz_* | xargs -P "$jobs" -I{} bash -c 'run_one {}'

echo "| target | seconds | executions | exec/s | coverage edges | features | corpus | crashes |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|"
for exe in build/fuzz/tests/fuzz/lsvdag_fuzz_*; do
  name=$(basename "$exe" | sed 's/^lsvdag_fuzz_//')
  log="$out/$name.log"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | grep -o 'cov: [0-9]* ft: [0-9]* corp: [0-9]*' | tail -1)
  cov=$(echo "$last" | awk '{print $2}'); ft=$(echo "$last" | awk '{print $4}')
  corp=$(echo "$last" | awk '{print $6}')
  crashes=$(ls "$out/findings" 2>/dev/null | grep -c "^$name-" || true)
  rc=$(cat "$out/$name.rc")
  [ "$rc" != 0 ] && crashes="$crashes (exit $rc)"
  echo "| $name | $seconds | ${execs:-?} | ${rate:-?} | ${cov:-?} | ${ft:-?} | ${corp:-?} | $crashes |"
done
