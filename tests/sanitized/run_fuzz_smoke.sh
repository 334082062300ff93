#!/usr/bin/env bash
# Short libFuzzer run of the case loader (test FuzzCaseLoaderSmoke, cmake/Sanitizers.cmake).
#   run_fuzz_smoke.sh FUZZER SEED_FILE...
# Copies the seeds into a temporary corpus, fuzzes for FUZZ_SECONDS (default 20) with a fixed
# seed, and fails if libFuzzer reports a crash, leak, timeout or out-of-memory. On failure the
# temporary directory, with the reproducer (crash-*, leak-*, timeout-*, oom-*) and the log, is
# kept and its path printed; reproduce with: FUZZER <reproducer>.
set -u
if (( $# < 2 )); then
  echo "usage: $0 FUZZER SEED_FILE..." >&2
  exit 2
fi
fuzzer=$1; shift
if [[ ! -x "$fuzzer" ]]; then
  echo "FAIL: fuzzer not built: $fuzzer" >&2
  exit 1
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/railcosim-fuzz.XXXXXX")
mkdir -p "$work/corpus" "$work/artifacts"
for s in "$@"; do cp -- "$s" "$work/corpus/"; done

"$fuzzer" -max_total_time="${FUZZ_SECONDS:-20}" -seed=1 -rss_limit_mb=1024 -timeout=5 \
  -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/fuzz.log" 2>&1
rc=$?

shopt -s nullglob
artifacts=("$work"/artifacts/*)
if (( rc != 0 || ${#artifacts[@]} > 0 )) || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$work/fuzz.log"; then
  tail -n 60 "$work/fuzz.log"
  echo "FAIL: fuzzer exit status $rc; artifacts: ${artifacts[*]:-none}; kept $work" >&2
  exit 1
fi
grep -E '^(#[0-9]+.*DONE|Done|stat::number_of_executed_units|stat::peak_rss_mb)' "$work/fuzz.log"
echo "corpus: $(ls "$work/corpus" | wc -l) inputs"
rm -rf -- "$work"
exit 0
