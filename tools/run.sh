#!/bin/sh
# `make run`: starts the service on 127.0.0.1:$PORT (8080) with $DB
# (./swashgap.db) and one local worker per core, says where it is and how
# to submit the reference case, and stays in the foreground until Ctrl-C
# (SIGINT), which shuts it down gracefully. A port that is in use is an
# error naming it (`make run PORT=8081` picks another).
# Usage: [PORT=N] [DB=FILE] tools/run.sh [BUILD_DIR] [extra `swashgap
# serve` options]
set -eu
B=${1:-build}
[ $# -gt 0 ] && shift
PORT=${PORT:-8080}
DB=${DB:-./swashgap.db}
ready=$(mktemp "${TMPDIR:-/tmp}/swashgap-ready-XXXXXX")
rm -f "$ready"
"$B/swashgap" serve --listen 127.0.0.1 --port "$PORT" --db "$DB" \
    --ready-file "$ready" "$@" &
pid=$!
trap 'kill -INT $pid 2>/dev/null || true' INT TERM
n=0
while [ ! -s "$ready" ]; do
    if ! kill -0 $pid 2>/dev/null; then
        wait $pid || exit $?
        exit 1
    fi
    n=$((n + 1))
    [ $n -lt 1000 ] || { echo "swashgap did not start"; exit 1; }
    sleep 0.01
done
url=$(cat "$ready")
rm -f "$ready"
cat <<MSG

swashgap is listening on $url (database $DB; Ctrl-C stops it)

the results page: $url/

submit the reference case (the paper's 75 cc pump over shaft revolutions,
about a minute):
  curl -s -H 'Content-Type: application/json' --data-binary @api/examples/reference-75cc.json $url/v1/jobs
or only its piston gap at one instant (milliseconds):
  curl -s -H 'Content-Type: application/json' --data-binary @api/examples/gap-piston.json $url/v1/jobs

then follow the Location it answers with; README.md shows the round trip.

MSG
status=0
wait $pid || status=$?
# a wait interrupted by the trap: wait for the daemon's own end
while kill -0 $pid 2>/dev/null; do
    wait $pid || status=$?
done
exit $status
