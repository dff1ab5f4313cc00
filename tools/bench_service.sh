#!/bin/sh
# The service benchmark of `make bench` (figures, never pass/fail):
#   1. the baseline: build/bare_httpd, one SQLite row per request, with an
#      epoll thread pool and with a thread per connection;
#   2. job status reads (GET /v1/jobs/{id}) on build/swashgap serve;
#   3. job submissions (POST /v1/jobs of the example case), with no local
#      workers, so that solves do not share the two cores with the HTTP
#      threads being measured;
#   4. the time to read a finished job's result, series and every field
#      (JSON and raw floats).
# wrk runs on the same machine (loopback) with 32 connections, once with
# one thread and once with two: on two cores the second wrk thread
# competes with the server's for the CPU, which shows in the tail.
# Usage: tools/bench_service.sh [BUILD_DIR]   (BENCH_SECONDS=5 by default)
set -eu
B=${1:-build}
DUR=${BENCH_SECONDS:-5}
here=$(cd "$(dirname "$0")/.." && pwd)
dir=$(mktemp -d "${TMPDIR:-/tmp}/swashgap-bench-XXXXXX")
pids=""

cleanup() {
    for p in $pids; do kill "$p" 2>/dev/null || true; done
    wait 2>/dev/null || true
    rm -rf "$dir"
}
trap cleanup EXIT INT TERM

command -v wrk >/dev/null || { echo "wrk is missing: make deps"; exit 1; }

# wrk with latencies; prints "rps p50 p99 errors"; $WT threads
measure() {
    wrk -t"${WT:-1}" -c32 -d"${DUR}s" --latency "$@" >"$dir/wrk.out" 2>&1
    awk '
        /Requests\/sec/ { rps = $2 }
        $1 == "50%" { p50 = $2 } $1 == "99%" { p99 = $2 }
        /Non-2xx or 3xx/ { bad = $NF }
        /Socket errors/ { sock = $0 }
        END { printf "%s %s %s %s\n", rps, p50, p99, (bad == "" ? 0 : bad) }
    ' "$dir/wrk.out"
}

start_service() { # name, extra args...
    name=$1
    shift
    "$B/swashgap" serve --port 0 --db "$dir/$name.db" \
        --ready-file "$dir/$name.url" "$@" 2>"$dir/$name.log" &
    pids="$pids $!"
    last_pid=$!
    n=0
    while [ ! -s "$dir/$name.url" ]; do
        n=$((n + 1))
        [ $n -lt 500 ] || { cat "$dir/$name.log"; exit 1; }
        sleep 0.01
    done
    url=$(cat "$dir/$name.url")
}

stop() { kill "$1"; wait "$1" 2>/dev/null || true; }

wait_done() { # url id
    n=0
    while ! curl -fs "$1/v1/jobs/$2" | grep -q '"state":"succeeded"'; do
        n=$((n + 1))
        [ $n -lt 3000 ] || { echo "job $2 did not finish"; exit 1; }
        sleep 0.02
    done
}

job_id() { sed -n 's/.*"id":"\([^"]*\)".*/\1/p' | head -n 1; }

row() { printf '| %-44s | %4s | %9s | %8s | %8s | %6s |\n' "$@"; }

# measures with one and with two wrk threads: row label, wrk args...;
# leaves the req/s of each in last_1 and last_2. measure's four words are
# split into the positional parameters on purpose.
# shellcheck disable=SC2046,SC2154
both() {
    label=$1
    shift
    for WT in 1 2; do
        set -- $(WT=$WT measure "$@") "$@"
        row "$label" "$WT" "$1" "$2" "$3" "$4"
        eval "last_$WT=$1"
        shift 4
    done
}

echo "swashgap service benchmark: wrk -c32 -d${DUR}s on loopback," \
    "$(nproc) cores"
echo
row "what" "wrk" "req/s" "p50" "p99" "errors"
row "---" "---" "---" "---" "---" "---"

for mode in pool-turbo pool per-connection; do
    "$B/bare_httpd" 0 "$dir/bare.db" "$mode" >"$dir/bare.port" &
    bp=$!
    pids="$pids $bp"
    while ! grep -q port "$dir/bare.port" 2>/dev/null; do sleep 0.01; done
    port=$(awk '{print $2}' "$dir/bare.port")
    both "bare handler + 1 SQLite row ($mode)" "http://127.0.0.1:$port/"
    # shellcheck disable=SC2154
    [ "$mode" = pool-turbo ] && bare=$last_1
    stop $bp
done

case_file="$here/api/examples/gap-piston.json"
start_service reads --workers 1 --no-request-log
id=$(curl -fs -H 'Content-Type: application/json' \
    --data-binary "@$case_file" "$url/v1/jobs" | job_id)
wait_done "$url" "$id"
both "GET /v1/jobs/{id} (status read)" "$url/v1/jobs/$id"
reads=$last_1
etag=$(curl -fsI "$url/v1/jobs/$id" | tr -d '\r' | sed -n 's/^ETag: //Ip')
both "GET /v1/jobs/{id}, If-None-Match (304)" -H "If-None-Match: $etag" \
    "$url/v1/jobs/$id"
stop $last_pid

start_service reads_logged --workers 1
id=$(curl -fs -H 'Content-Type: application/json' \
    --data-binary "@$case_file" "$url/v1/jobs" | job_id)
wait_done "$url" "$id"
WT=1
# shellcheck disable=SC2046
set -- $(measure "$url/v1/jobs/$id")
row "GET /v1/jobs/{id}, a log line per request" 1 "$1" "$2" "$3" "$4"
stop $last_pid

start_service submits --workers 0 --no-request-log
export BENCH_CASE="$case_file"
both "POST /v1/jobs (submission, canonical case)" \
    -s "$here/tests/bench/submit.lua" "$url/v1/jobs"
submits=$last_1
queued=$(curl -fs "$url/v1/metrics" | awk '/^swashgap_queue_depth/ {print $2}')
stop $last_pid

echo
awk -v r="$reads" -v b="$bare" -v s="$submits" 'BEGIN {
    printf "status reads (1 wrk thread): %.0f/s = %.0f %% of the bare " \
           "handler (pool-turbo, %.0f/s); goal >= 10000/s and >= 50 %%\n",
           r, 100 * r / b, b
    printf "submissions (1 wrk thread): %.0f/s; goal >= 3000/s\n", s }'
echo "jobs queued by the submission run: $queued"

# 4. a full result: summary, series and every field, as one client reads it
start_service result --workers 1 --no-request-log
big="$dir/big.json"
sed 's/"cavitation": "guembel"/"cavitation": "guembel", "grid": {"piston": [256, 128]}/' \
    "$case_file" >"$big"
for which in default 256x128; do
    f=$case_file
    [ "$which" = default ] || f=$big
    id=$(curl -fs -H 'Content-Type: application/json' --data-binary "@$f" \
        "$url/v1/jobs" | job_id)
    wait_done "$url" "$id"
    hrefs=$(curl -fs "$url/v1/jobs/$id/fields" | tr ',' '\n' |
        sed -n 's/.*"href":"\([^"]*\)".*/\1/p')
    for fmt in json binary; do
        accept="application/json"
        [ $fmt = json ] || accept="application/octet-stream"
        t0=$(date +%s%N)
        bytes=0
        for p in "/v1/jobs/$id/result" "/v1/jobs/$id/series" $hrefs; do
            a="application/json"
            case $p in */fields/*) a=$accept ;; esac
            n=$(curl -fs -o /dev/null -w '%{size_download}' -H "Accept: $a" \
                "$url$p")
            bytes=$((bytes + n))
        done
        t1=$(date +%s%N)
        nf=$(echo "$hrefs" | grep -c . || true)
        echo "full result, $which grid, fields as $fmt: $(( (t1 - t0) / 1000000 )) ms" \
            "for result + series + $nf fields, $bytes bytes" \
            "(one curl per request)"
    done
done
stop $last_pid
