#!/bin/sh
# Runs a command on a loaded machine: N stress-ng CPU hogs at the same
# priority beside it for as long as it runs (make test-loaded runs
# make test so). On these 2-core machines N = 4 gives the command about a
# third of the CPU it had: what a shared CI runner or a machine solving a
# study does to it. A test that passes idle and fails here measures time,
# not behaviour.
# The hogs end with this script however it ends: a trap for the signals
# that can be caught, and a watchdog for the rest (a SIGKILL, or a SIGPIPE
# before the trap was set: `make -n` runs this line, as it runs every line
# that calls $(MAKE), and one piped into head once left four hogs running
# for an hour).
# Usage: tools/loaded.sh N COMMAND [ARGS...]
set -eu

n=$1
shift
stress-ng --cpu "$n" --cpu-method int64 --quiet &
hogs=$!
stop_hogs() {
    kill "$hogs" 2>/dev/null || true
    wait "$hogs" 2>/dev/null || true
}
trap stop_hogs EXIT
trap 'exit 129' HUP
trap 'exit 130' INT
trap 'exit 141' PIPE
trap 'exit 143' TERM
self=$$
(
    while kill -0 "$self" 2>/dev/null; do sleep 2; done
    kill "$hogs" 2>/dev/null || true
) >/dev/null 2>&1 &
start=$(date +%s)
status=0
"$@" || status=$?
echo "loaded.sh: $n CPU hogs beside it; $(($(date +%s) - start)) s, exit status $status"
exit "$status"
