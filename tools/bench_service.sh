#!/bin/sh
# The service benchmark of `make bench` (figures, never pass/fail).
#
#  1. Threading modes: build/bare_httpd (libmicrohttpd answering with one
#     SQLite row, nothing else) with an epoll thread pool, the same with
#     MHD_USE_TURBO (the service's configuration), and a thread per
#     connection; wrk with one and with two threads.
#  2. The service against that baseline, interleaved over $ROUNDS rounds
#     so that the machine's noise hits both alike; medians are reported:
#     the bare handler (pool-turbo), job status reads (GET /v1/jobs/{id}),
#     the same with If-None-Match (304), and submissions (POST /v1/jobs of
#     the example case) on a daemon with no local workers, so that solves
#     do not take the cores the HTTP threads are measured on. Each round
#     also measures latency at the goal rates (10,000 reads/s, 3,000
#     submissions/s), with every connection paced by tests/bench/paced.lua,
#     since latency at saturation is only queueing. Submissions run on two
#     daemons, with group commit (the default: concurrent submissions
#     share a transaction) and without (--no-group-commit), so that the
#     lever is measured against its baseline in the same rounds. Both
#     daemons have no admission limits (--max-queued 0 --submit-rate 0):
#     the benchmark measures what the limits would refuse. Medians and the
#     range (min-max) over the rounds are reported.
#  3. The time to read a finished job's result, series and every field,
#     as JSON and as raw floats.
# wrk runs on the same machine (loopback) with 32 connections.
# Usage: tools/bench_service.sh [BUILD_DIR]
#   BENCH_SECONDS (5) per measurement, BENCH_ROUNDS (3)
set -eu
B=${1:-build}
DUR=${BENCH_SECONDS:-5}
ROUNDS=${BENCH_ROUNDS:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
dir=$(mktemp -d "${TMPDIR:-/tmp}/swashgap-bench-XXXXXX")
pids=""
case_file="$here/api/examples/gap-piston.json"

cleanup() {
    for p in $pids; do kill "$p" 2>/dev/null || true; done
    wait 2>/dev/null || true
    rm -rf "$dir"
}
trap cleanup EXIT INT TERM

command -v wrk >/dev/null || { echo "wrk is missing: make deps"; exit 1; }

# wrk -t$1 with latencies on the rest; prints "req/s p50 p99 non-2xx"
measure() {
    t=$1
    shift
    wrk -t"$t" -c32 -d"${DUR}s" --latency "$@" >"$dir/wrk.out" 2>&1 ||
        { echo "wrk failed:" >&2; cat "$dir/wrk.out" >&2; }
    awk '
        /Requests\/sec/ { rps = $2 }
        $1 == "50%" { p50 = $2 } $1 == "99%" { p99 = $2 }
        /Non-2xx or 3xx/ { bad = $NF }
        END { printf "%s %s %s %s\n", rps, p50, p99, (bad == "" ? 0 : bad) }
    ' "$dir/wrk.out"
}

start_bare() { # mode; sets bare_url and last_pid
    rm -f "$dir/bare-$1.port"
    "$B/bare_httpd" 0 "$dir/bare-$1.db" "$1" >"$dir/bare-$1.port" &
    last_pid=$!
    pids="$pids $last_pid"
    while ! grep -q 'port [0-9]' "$dir/bare-$1.port" 2>/dev/null; do
        sleep 0.01
    done
    bare_url="http://127.0.0.1:$(awk '{print $2}' "$dir/bare-$1.port")/"
}

start_service() { # name, extra args...; sets url and last_pid
    name=$1
    shift
    "$B/swashgap" serve --port 0 --db "$dir/$name.db" \
        --ready-file "$dir/$name.url" --max-queued 0 --submit-rate 0 "$@" \
        2>"$dir/$name.log" &
    last_pid=$!
    pids="$pids $last_pid"
    n=0
    while [ ! -s "$dir/$name.url" ]; do
        n=$((n + 1))
        [ $n -lt 500 ] || { cat "$dir/$name.log"; exit 1; }
        sleep 0.01
    done
    url=$(cat "$dir/$name.url")
}

stop() { kill "$1"; wait "$1" 2>/dev/null || true; }

submit_one() { # url file; prints the job id once it succeeded
    id=$(curl -fs -H 'Content-Type: application/json' --data-binary "@$2" \
        "$1/v1/jobs" | sed -n 's/.*"id":"\([^"]*\)".*/\1/p')
    n=0
    while ! curl -fs "$1/v1/jobs/$id" | grep -q '"state":"succeeded"'; do
        n=$((n + 1))
        [ $n -lt 3000 ] || { echo "job $id did not finish" >&2; exit 1; }
        sleep 0.02
    done
    echo "$id"
}

row() { printf '| %-42s | %3s | %9s | %9s | %9s | %5s |\n' "$@"; }

# the median of the numbers on stdin (a duration keeps its unit)
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
# "min-max" of column $1 of the rounds of what ($2)
span() {
    awk -v c="$1" -v w="$2" '$1 == w {print $c}' "$dir/rounds" | sort -g |
        awk '{ v[NR] = $1 } END { printf "%s-%s", v[1], v[NR] }'
}
# wrk prints 1.23ms, 456.00us or 1.02s: in ms
to_ms() {
    awk '{ v = $1; u = v; gsub(/[0-9.]/, "", u); sub(/[a-z]+$/, "", v);
           printf "%.2f\n", v * (u == "us" ? 0.001 : u == "s" ? 1000 : 1) }'
}

echo "swashgap service benchmark: wrk -c32 -d${DUR}s on loopback," \
    "$(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ)"
echo
echo "1. Threading modes of a bare libmicrohttpd + SQLite handler"
echo
row "handler" "wrk" "req/s" "p50" "p99" "!2xx"
row "---" "---" "---" "---" "---" "---"
for mode in pool pool-turbo per-connection; do
    start_bare "$mode"
    for wt in 1 2; do
        # shellcheck disable=SC2046
        set -- $(measure "$wt" "$bare_url")
        row "bare, $mode" "$wt" "$1" "$2" "$3" "$4"
    done
    stop "$last_pid"
done

echo
echo "2. The service against the bare handler, $ROUNDS rounds interleaved," \
    "1 wrk thread"
echo
start_bare pool-turbo
bare_pid=$last_pid
base=$bare_url
start_service reads --workers 1 --no-request-log
reads_pid=$last_pid
reads=$url
id=$(submit_one "$url" "$case_file")
etag=$(curl -fsI "$url/v1/jobs/$id" | tr -d '\r' | sed -n 's/^ETag: //Ip')
start_service submits --workers 0 --no-request-log
submits_pid=$last_pid
submits=$url
start_service nogc --workers 0 --no-request-log --no-group-commit
nogc_pid=$last_pid
nogc=$url
export BENCH_CASE="$case_file"
row "what (round)" "#" "req/s" "p50" "p99" "!2xx"
row "---" "---" "---" "---" "---" "---"
: >"$dir/rounds"
r=1
while [ $r -le "$ROUNDS" ]; do
    # the saturating submission run last: it leaves the WAL for the
    # daemon's checkpoints to write, which would be measured as the next
    # run's latency; each run starts after a pause for that reason
    for what in bare reads notmod reads@10k submits@3k nogc@3k submits \
        nogc; do
        sleep 2
        case $what in
        bare) set -- "$base" ;;
        reads) set -- "$reads/v1/jobs/$id" ;;
        notmod) set -- -H "If-None-Match: $etag" "$reads/v1/jobs/$id" ;;
        submits) set -- -s "$here/tests/bench/submit.lua" "$submits/v1/jobs" ;;
        nogc) set -- -s "$here/tests/bench/submit.lua" "$nogc/v1/jobs" ;;
        reads@10k)
            set -- -s "$here/tests/bench/paced.lua" "$reads/v1/jobs/$id"
            export BENCH_DELAY_MS=2.6 BENCH_PACED_CASE=
            ;;
        submits@3k | nogc@3k)
            u=$submits
            [ "$what" = submits@3k ] || u=$nogc
            set -- -s "$here/tests/bench/paced.lua" "$u/v1/jobs"
            export BENCH_DELAY_MS=8.5 BENCH_PACED_CASE="$case_file"
            ;;
        esac
        # shellcheck disable=SC2046
        set -- $(measure 1 "$@")
        row "$what" "$r" "$1" "$2" "$3" "$4"
        echo "$what $1 $(echo "$2" | to_ms) $(echo "$3" | to_ms) $4" \
            >>"$dir/rounds"
    done
    r=$((r + 1))
done
echo
echo "median of the rounds (min-max)"
echo
printf '| %-12s | %-20s | %-18s | %-20s | %5s |\n' what req/s "p50 ms" \
    "p99 ms" '!2xx'
printf '| %-12s | %-20s | %-18s | %-20s | %5s |\n' --- --- --- --- ---
for what in bare reads notmod reads@10k submits@3k nogc@3k submits nogc; do
    rps=$(awk -v w=$what '$1 == w {print $2}' "$dir/rounds" | median)
    bad=$(awk -v w=$what '$1 == w {s += $5} END {print s}' "$dir/rounds")
    printf '| %-12s | %-20s | %-18s | %-20s | %5s |\n' "$what" \
        "$rps ($(span 2 "$what"))" "$(awk -v w=$what '$1 == w {print $3}' \
        "$dir/rounds" | median) ($(span 3 "$what"))" \
        "$(awk -v w=$what '$1 == w {print $4}' "$dir/rounds" | median) \
($(span 4 "$what"))" "$bad"
    case $what in *@*) ;; *) eval "med_$what=$rps" ;; esac
done
# the ratio of status reads to the bare handler, round by round
ratios=$(awk '$1 == "bare" { b[++nb] = $2 } $1 == "reads" { r[++nr] = $2 }
    END { for (k = 1; k <= nr; k++) printf "%.0f\n", 100 * r[k] / b[k] }' \
    "$dir/rounds" | sort -g | awk '{ v[NR] = $1 } END { printf "%s-%s", v[1],
    v[NR] }')
echo
echo "status reads / bare handler, per round: $ratios %"
queued=$(curl -fs "$submits/v1/metrics" |
    awk '/^swashgap_queue_depth/ {print $2}')
# shellcheck disable=SC2154
awk -v r="$med_reads" -v b="$med_bare" -v s="$med_submits" 'BEGIN {
    printf "\nstatus reads %.0f/s = %.0f %% of the bare handler (%.0f/s);" \
           " goal >= 10000/s and >= 50 %%\n", r, 100 * r / b, b
    printf "submissions %.0f/s; goal >= 3000/s\n", s }'
echo "(bare = one SQLite row and nothing else; notmod = the same read" \
    "answered 304; @ = paced to that rate, 32 connections; jobs queued in" \
    "all: $queued)"
stop "$bare_pid"
stop "$submits_pid"
stop "$nogc_pid"

echo
echo "3. Reading a whole result: summary, series and every field, one curl"
echo "   process each on one kept-alive connection (loopback)"
echo
big="$dir/big.json"
sed 's/"cavitation": "guembel"/"cavitation": "guembel", "grid": {"piston": [256, 128]}/' \
    "$case_file" >"$big"
for which in default 256x128; do
    f=$case_file
    [ "$which" = default ] || f=$big
    id=$(submit_one "$reads" "$f")
    fields=$(curl -fs "$reads/v1/jobs/$id/fields" | tr ',' '\n' |
        sed -n "s|.*\"href\":\"\\([^\"]*\\)\".*|$reads\\1|p")
    nf=$(echo "$fields" | grep -c . || true)
    for fmt in json octet-stream; do
        t0=$(date +%s%N)
        # shellcheck disable=SC2086
        bytes=$( (curl -fs -w '%{size_download}\n' -o /dev/null -o /dev/null \
            "$reads/v1/jobs/$id/result" "$reads/v1/jobs/$id/series"
        for u in $fields; do printf 'url = "%s"\noutput = /dev/null\n' "$u"; done |
            curl -fs -K - -w '%{size_download}\n' -H "Accept: application/$fmt") |
            awk '{ s += $1 } END { print s }')
        t1=$(date +%s%N)
        echo "$which grid: result + series + $nf fields as $fmt:" \
            "$(((t1 - t0) / 1000000)) ms, $bytes bytes"
    done
done
stop "$reads_pid"
