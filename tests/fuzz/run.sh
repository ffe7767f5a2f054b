#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
#
# Runs each libFuzzer harness of the `fuzz` preset in turn (one at a time) and prints, per
# harness, executions, exec/s, coverage (cov/ft), corpus size and what it found.
#
#   tests/fuzz/run.sh [seconds] [harness...]    default: 600 s each, harnesses binary experiment world
#
# Each harness starts from a copy of tests/fuzz/corpus/<harness>/ in build/fuzz/fuzz-work/ (the
# committed corpus is never written), logs to build/fuzz/fuzz-work/<harness>.log and writes
# what it finds to build/fuzz/fuzz-work/<harness>-artifacts/. LARA_FUZZ_RUNS=<n> also stops
# each harness after n executions, whichever comes first. Limits: -rss_limit_mb=2048,
# -timeout=10. The experiment harness runs in fork mode with out-of-memory and timeout reports
# recorded rather than fatal (valid experiments can need gigabytes or minutes to build; see
# docs/fuzzing.md); a crash still stops it. Exit status 1 when any harness found something.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="$ROOT/build/fuzz"
WORK="$BUILD/fuzz-work"
SECONDS_EACH="${1:-600}"
shift || true
HARNESSES=("$@")
if ((${#HARNESSES[@]} == 0)); then HARNESSES=(binary experiment world); fi

mkdir -p "$WORK"
summary=()
found_any=0
for h in "${HARNESSES[@]}"; do
  exe="$BUILD/tests/fuzz/lara_fuzz_$h"
  if [[ ! -x "$exe" ]]; then
    echo "run.sh: $exe is missing; build the fuzz preset first (./setup.sh fuzz)" >&2
    exit 2
  fi
  corpus="$WORK/$h-corpus"
  artifacts="$WORK/$h-artifacts"
  log="$WORK/$h.log"
  rm -rf "$artifacts"
  mkdir -p "$corpus" "$artifacts"
  cp -n "$ROOT/tests/fuzz/corpus/$h/"* "$corpus/" 2>/dev/null || true
  opts=(-rss_limit_mb=2048 -timeout=10 -max_total_time="$SECONDS_EACH" -print_final_stats=1
        -artifact_prefix="$artifacts/")
  if [[ -n "${LARA_FUZZ_RUNS:-}" ]]; then opts+=(-runs="$LARA_FUZZ_RUNS"); fi
  if [[ "$h" == experiment ]]; then opts+=(-fork=1 -ignore_ooms=1 -ignore_timeouts=1); fi
  echo "== $h: ${SECONDS_EACH}s ${LARA_FUZZ_RUNS:+or $LARA_FUZZ_RUNS runs }($exe ${opts[*]} $corpus)"
  start=$(date +%s)
  set +e
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" "$exe" "${opts[@]}" "$corpus" >"$log" 2>&1
  status=$?
  set -e
  elapsed=$(( $(date +%s) - start ))
  # The last status line: "#N ... cov: C ft: F corp: X ... exec/s: E" (fork mode: "#N: cov: ...").
  # In fork mode the children's lines ("#N\tNEW ...") are in the log too: take the parent's.
  pattern='^#[0-9]+[[:space:]]'
  if [[ "$h" == experiment ]]; then pattern='^#[0-9]+: '; fi
  last="$(grep -E "$pattern" "$log" | grep 'cov:' | tail -n 1 || true)"
  field() { sed -nE "s/.*$1 ([^ ]+).*/\\1/p" <<<"$last"; }
  execs="$(sed -nE 's/^#([0-9]+).*/\1/p' <<<"$last")"
  if [[ "$h" != experiment ]]; then
    stat_execs="$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+)/\1/p' "$log" | tail -n 1)"
    execs="${stat_execs:-$execs}"
  fi
  rate=$(( elapsed > 0 ? ${execs:-0} / elapsed : 0 ))
  files=$(find "$corpus" -type f | wc -l)
  kb=$(du -sk "$corpus" | cut -f1)
  found=$(find "$artifacts" -type f | wc -l)
  ooms=$(find "$artifacts" -type f -name 'oom-*' | wc -l)
  timeouts=$(find "$artifacts" -type f -name 'timeout-*' | wc -l)
  crashes=$((found - ooms - timeouts))
  if ((crashes > 0)); then found_any=1; fi
  if [[ "$h" != experiment ]] && ((status != 0 || ooms + timeouts > 0)); then found_any=1; fi
  summary+=("$(printf '%-11s %6ss %10s %8s %6s %7s %6s files %6s KB   crashes %s, ooms %s, timeouts %s (exit %s)' \
    "$h" "$elapsed" "${execs:-?}" "$rate" "$(field cov:)" "$(field ft:)" "$files" "$kb" "$crashes" "$ooms" "$timeouts" "$status")")
done

echo
printf '%-11s %7s %10s %8s %6s %7s %12s %9s   %s\n' harness time execs exec/s cov ft corpus size found
for line in "${summary[@]}"; do echo "$line"; done
echo "logs and artifacts: $WORK"
exit "$found_any"
