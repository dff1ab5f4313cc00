#!/bin/sh
# Runs each libFuzzer target of tests/fuzz/ for a bounded time (make fuzz).
# Usage: tools/fuzz.sh BUILD_DIR SECONDS [TARGET...]
#   BUILD_DIR holds fuzz_TARGET (built by make fuzz-build) and fuzz-dict;
#   each target runs SECONDS on its corpus: BUILD_DIR/corpus/TARGET (what
#   the fuzzer found, kept between runs) after the seeds, the checked-in
#   tests/fuzz/corpus/TARGET (the examples' shapes and every input that
#   once failed) and, for the case and the submission, api/examples.
# A crash, a leak, undefined behaviour or an input slower than 10 s stops
# the run with the input saved as BUILD_DIR/crash-TARGET-*; the exit status
# is then non-zero.
set -eu

b=$1
seconds=$2
shift 2
targets=${*:-case submission design worker}

"$b/fuzz-dict" >"$b/case.dict"
for t in $targets; do
    mkdir -p "$b/corpus/$t"
    seeds="tests/fuzz/corpus/$t"
    case $t in
    case | submission) seeds="$seeds api/examples" ;;
    esac
    echo "  FUZZ    $t for ${seconds}s"
    # shellcheck disable=SC2086 # seeds is a list of directories
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
        "$b/fuzz_$t" -max_total_time="$seconds" -timeout=10 \
        -dict="$b/case.dict" -print_final_stats=1 \
        -artifact_prefix="$b/crash-$t-" "$b/corpus/$t" $seeds \
        >"$b/fuzz-$t.log" 2>&1 || {
        tail -n 40 "$b/fuzz-$t.log"
        echo "fuzz_$t failed: see $b/fuzz-$t.log and $b/crash-$t-*" >&2
        exit 1
    }
    grep -E '^stat::number_of_executed_units|^stat::new_units_added' \
        "$b/fuzz-$t.log" | tr '\n' ' ' | sed 's/^/          /'
    echo
done
