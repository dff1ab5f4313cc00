#!/bin/sh
# The Slurm benchmark of `make bench` (figures, never pass/fail), on the
# one-node cluster of tools/slurm_cluster.sh:
#
#  1. Throughput: a batch of $JOBS short cycles (the reference pump of
#     api/examples/reference-75cc.json on coarse grids, isothermal, 6 degree
#     steps, 2 revolutions settled to 50 %, as the Slurm tests run it,
#     derived here by tests/browser/cases.mjs) submitted at once to a fresh
#     daemon, from the first submission to the last result (the jobs'
#     created_at and finished_at), with 1 and 2 Slurm workers (submitted
#     by the daemon when the batch arrives, so their start is in the
#     figure) and, as the baseline, 1 and 2 local workers already waiting.
#     Slurm runs each job in a session of its own, which the kernel's
#     autogroup scheduler gives its own share of the CPUs; the daemon's
#     own local workers share the daemon's session, so on a machine that
#     others load they get less CPU than Slurm's. The baseline is
#     therefore `swashgap worker` processes this script starts, each in
#     its own session (setsid), beside a daemon with --workers 0. The
#     mean solve time of each batch shows what share the workers got;
#     "busy" (jobs x mean solve / (workers x batch time)) is the fraction
#     of the workers' time spent solving, which that share does not move:
#     what the rest costs (a Slurm worker's start, claims, uploads).
#     Interleaved over $ROUNDS rounds; the range over them.
#  2. A worker's start: one gap job submitted to an idle daemon, from its
#     created_at to its started_at (the claim): on Slurm (the executor
#     submits, slurmctld schedules, slurmd starts the batch script, the
#     worker connects and claims), and locally (`swashgap worker` started
#     by this script right after the submission, as a supervisor would).
#     $STARTS of each, interleaved; the range and the median.
# Needs root and Slurm (tools/deps.sh); elsewhere it says so and ends.
# Usage: tools/bench_slurm.sh [BUILD_DIR]
#   BENCH_SLURM_ROUNDS (3), BENCH_SLURM_JOBS (40), BENCH_SLURM_STARTS (5)
set -eu
B=${1:-build}
ROUNDS=${BENCH_SLURM_ROUNDS:-3}
JOBS=${BENCH_SLURM_JOBS:-40}
STARTS=${BENCH_SLURM_STARTS:-5}
here=$(cd "$(dirname "$0")/.." && pwd)
LOCK=/tmp/swashgap-slurm.lock

if ! reason=$(sh "$here/tools/slurm_cluster.sh" check 2>&1); then
    echo "bench_slurm: skipped: $reason"
    exit 0
fi
dir=$(mktemp -d "${TMPDIR:-/tmp}/swashgap-bench-slurm-XXXXXX")
chmod 755 "$dir"
pid=""
workers=""
cleanup() {
    for wp in $workers; do kill "$wp" 2>/dev/null || true; done
    [ -z "$pid" ] || { kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; } ||
        true
    sh "$here/tools/slurm_cluster.sh" stop "$dir/cluster" 9>&- || true
    rm -rf "$dir"
}
trap cleanup EXIT INT TERM

# the cluster's ports are fixed: one user at a time
exec 9>"$LOCK"
if ! flock -w 900 9; then
    echo "bench_slurm: $LOCK stayed taken for 15 minutes" >&2
    exit 1
fi
sh "$here/tools/slurm_cluster.sh" start "$dir/cluster" 9>&-
export SLURM_CONF="$dir/cluster/slurm.conf"

node --input-type=module -e "
import { smallCycle } from '$here/tests/browser/cases.mjs';
console.log(JSON.stringify(smallCycle((c) => {
    c.name = 'short cycle';
    Object.assign(c.numerics, { step_deg: 6, revolutions: 2,
        max_revolutions: 4, periodic_tolerance: 0.5, fields_every_deg: 60 });
})));" >"$dir/cycle.json"
gap="$here/api/examples/gap-piston.json"

# Starts a daemon with a fresh database holding a worker token (in
# $token) and the given options; sets url.
start_daemon() {
    rm -f "$dir/db" "$dir/db-wal" "$dir/db-shm" "$dir/ready"
    token=$("$B/swashgap" token create --role worker --name bench \
        --db "$dir/db" 2>/dev/null)
    "$B/swashgap" serve --port 0 --db "$dir/db" --ready-file "$dir/ready" \
        --no-request-log "$@" >>"$dir/daemon.log" 2>&1 9>&- &
    pid=$!
    n=0
    until [ -s "$dir/ready" ]; do
        n=$((n + 1))
        if [ $n -gt 1500 ] || ! kill -0 "$pid" 2>/dev/null; then
            echo "bench_slurm: the daemon did not start:" >&2
            tail -n 20 "$dir/daemon.log" >&2
            exit 1
        fi
        sleep 0.01
    done
    url=$(cat "$dir/ready")
}

stop_daemon() {
    for wp in $workers; do kill "$wp" 2>/dev/null || true; done
    for wp in $workers; do wait "$wp" 2>/dev/null || true; done
    workers=""
    kill "$pid"
    wait "$pid" || true
    pid=""
}

# Starts a local worker in a session of its own (the daemon's token).
local_worker() { # name, more options
    name=$1
    shift
    SWASHGAP_TOKEN=$token setsid "$B/swashgap" worker --server "$url" \
        --name "$name" "$@" 2>>"$dir/worker.log" 9>&- &
    workers="$workers $!"
}

submit() { # case file; prints the job id
    curl -sf -H 'Content-Type: application/json' --data-binary @"$1" \
        "$url/v1/jobs" | grep -o '"id":"j_[^"]*"' | cut -d'"' -f4
}

# Seconds since the epoch of an RFC 3339 time.
epoch() { date -d "$1" +%s.%N; }

succeeded() {
    curl -sf "$url/v1/metrics" |
        awk '$1 == "swashgap_jobs{state=\"succeeded\"}" { print $2 }'
}

# Submits the batch, waits for every job; prints jobs per minute.
batch() {
    k=0
    while [ $k -lt "$JOBS" ]; do
        submit "$dir/cycle.json" >/dev/null
        k=$((k + 1))
    done
    n=0
    while [ "$(succeeded)" != "$JOBS" ]; do
        n=$((n + 1))
        if [ $n -gt 3000 ]; then
            echo "bench_slurm: the batch did not finish in 10 minutes" >&2
            exit 1
        fi
        sleep 0.2
    done
    list=$(curl -sf "$url/v1/jobs?page_size=200")
    first=$(echo "$list" | grep -o '"created_at":"[^"]*"' | cut -d'"' -f4 |
        sort | head -n 1)
    last=$(echo "$list" | grep -o '"finished_at":"[^"]*"' | cut -d'"' -f4 |
        sort | tail -n 1)
    solve=$(curl -sf "$url/v1/metrics" | awk '
        $1 == "swashgap_solve_duration_seconds_sum" { s = $2 }
        $1 == "swashgap_solve_duration_seconds_count" { n = $2 }
        END { printf "%.2f", s / n }')
    awk -v a="$(epoch "$first")" -v b="$(epoch "$last")" -v n="$JOBS" \
        -v s="$solve" 'BEGIN { printf "%.1f %s\n", 60 * n / (b - a), s }'
}

# The job's time from creation to claim, ms, once it has succeeded.
start_ms() { # job id
    n=0
    until curl -sf "$url/v1/jobs/$1" | grep -q '"state":"succeeded"'; do
        n=$((n + 1))
        [ $n -lt 3000 ] || { echo "bench_slurm: job $1 stuck" >&2; exit 1; }
        sleep 0.02
    done
    job=$(curl -sf "$url/v1/jobs/$1")
    c=$(echo "$job" | grep -o '"created_at":"[^"]*"' | cut -d'"' -f4)
    s=$(echo "$job" | grep -o '"started_at":"[^"]*"' | cut -d'"' -f4)
    awk -v a="$(epoch "$c")" -v b="$(epoch "$s")" \
        'BEGIN { printf "%.0f\n", 1000 * (b - a) }'
}

no_slurm_job() {
    n=0
    while [ -n "$(squeue -h -t PD,R,CG -o %i)" ]; do
        n=$((n + 1))
        [ $n -lt 600 ] || { echo "bench_slurm: Slurm jobs stay" >&2; exit 1; }
        sleep 0.1
    done
}

# "min-max (median m)" of numbers on stdin
range() {
    sort -n | awk '{ v[NR] = $1 } END {
        m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2;
        printf "%s-%s (median %s, %d runs)\n", v[1], v[NR], m, NR }'
}

echo "== Slurm: $JOBS short cycles, jobs/min (one node, $(nproc) cores) =="
: >"$dir/tp"
r=1
while [ "$r" -le "$ROUNDS" ]; do
    for w in 1 2; do
        start_daemon --workers 0
        k=1
        while [ $k -le "$w" ]; do
            local_worker "bench-$k"
            k=$((k + 1))
        done
        echo "local$w $(batch)" >>"$dir/tp"
        stop_daemon
        no_slurm_job
        start_daemon --executor slurm --slurm-max-workers "$w" \
            --slurm-idle-exit-s 5 --slurm-poll-ms 250 --slurm-chdir "$dir"
        echo "slurm$w $(batch)" >>"$dir/tp"
        stop_daemon
    done
    echo "round $r (jobs/min, mean solve s): $(awk '{ a[NR] = $0 } END {
        for (k = NR - 3; k <= NR; k++) printf "%s  ", a[k] }' "$dir/tp")"
    r=$((r + 1))
done
for k in local1 slurm1 local2 slurm2; do
    printf '%-8s jobs/min %s\n' "$k" "$(awk -v k="$k" '$1 == k { print $2 }' \
        "$dir/tp" | range)"
    printf '%-8s solve s  %s\n' "$k" "$(awk -v k="$k" '$1 == k { print $3 }' \
        "$dir/tp" | range)"
    printf '%-8s busy     %s\n' "$k" "$(awk -v k="$k" '$1 == k {
        w = substr(k, length(k)); printf "%.3f\n", $2 * $3 / (60 * w) }' \
        "$dir/tp" | range)"
done
for w in 1 2; do
    printf 'slurm%s / local%s: %s\n' "$w" "$w" "$(awk -v w="$w" '
        $1 == "local" w { l[++nl] = $2 } $1 == "slurm" w { s[++ns] = $2 }
        END { for (k = 1; k <= ns; k++) print s[k] / l[k] }' "$dir/tp" |
        awk '{ printf "%.2f\n", $1 }' | range)"
done

echo "== a worker's start: submission to claim, ms =="
: >"$dir/st"
k=1
while [ "$k" -le "$STARTS" ]; do
    start_daemon --executor slurm --slurm-max-workers 1 \
        --slurm-idle-exit-s 1 --slurm-poll-ms 250 --slurm-chdir "$dir"
    id=$(submit "$gap")
    echo "slurm $(start_ms "$id")" >>"$dir/st"
    stop_daemon
    no_slurm_job
    start_daemon --workers 0
    id=$(submit "$gap")
    local_worker "start-$k" --max-jobs 1
    echo "local $(start_ms "$id")" >>"$dir/st"
    stop_daemon
    k=$((k + 1))
done
for k in local slurm; do
    printf '%-8s %s\n' "$k" "$(awk -v k="$k" '$1 == k { print $2 }' \
        "$dir/st" | range)"
done
