#!/bin/sh
# Runs a command on a loaded machine: N stress-ng CPU hogs at the same
# priority beside it for as long as it runs (make test-loaded runs
# make test so). On these 2-core machines N = 4 gives the command about a
# third of the CPU it had: what a shared CI runner or a machine solving a
# study does to it. A test that passes idle and fails here measures time,
# not behaviour (docs/verification.md, "On a loaded machine").
# Usage: tools/loaded.sh N COMMAND [ARGS...]
set -eu

n=$1
shift
stress-ng --cpu "$n" --cpu-method int64 --quiet &
hogs=$!
trap 'kill "$hogs" 2>/dev/null; wait "$hogs" 2>/dev/null || true' EXIT INT TERM
start=$(date +%s)
status=0
"$@" || status=$?
echo "loaded.sh: $n CPU hogs beside it; $(($(date +%s) - start)) s, exit status $status"
exit "$status"
