#!/bin/sh
# A one-node Slurm cluster in a scratch folder, without systemd: munged
# (as the munge user), slurmctld and slurmd (as root), every file they
# write (key, sockets, state, spool, logs, PID files, slurm.conf) under
# DIR. The tests of the Slurm executor (tests/integration/test_slurm.c)
# and tools/bench_slurm.sh run on it; docs/slurm.md explains the
# settings.
#
# Usage: tools/slurm_cluster.sh start DIR [CPUS]  (waits until the node is
#                                                  idle; CPUS: the node's
#                                                  CPUs, default the cores)
#        tools/slurm_cluster.sh stop DIR          (kills the daemons by
#                                                  their PID files, waits)
#        tools/slurm_cluster.sh check             (can a cluster start
#                                                  here? exit 0, or 3 with
#                                                  the reason)
# Clients need SLURM_CONF=DIR/slurm.conf. Slurm's ports are fixed (6817,
# 6818), so only one such cluster runs on a host at a time: callers hold
# the lock /tmp/swashgap-slurm.lock (flock) from start to stop. Since they
# do, start first stops a cluster that an earlier caller left running (its
# folder is recorded in /tmp/swashgap-slurm.current).
# Exit codes: 0 ok, 1 failed (the daemons' logs are printed), 2 usage,
# 3 Slurm cannot run here (not installed, not root, ports taken).
set -eu
CURRENT=/tmp/swashgap-slurm.current

usage() {
    echo "usage: $0 start DIR [CPUS] | stop DIR | check" >&2
    exit 2
}

# Exits 3 with the reason when this host cannot run the cluster.
check() {
    for c in munged slurmctld slurmd sbatch squeue scancel sinfo setpriv; do
        if ! command -v "$c" >/dev/null 2>&1; then
            echo "slurm_cluster: $c is not installed (tools/deps.sh" \
                "installs munge, slurmctld, slurmd, slurm-client)" >&2
            exit 3
        fi
    done
    if [ "$(id -u)" -ne 0 ]; then
        echo "slurm_cluster: slurmd must run as root" >&2
        exit 3
    fi
    if ! id munge >/dev/null 2>&1; then
        echo "slurm_cluster: there is no munge user" >&2
        exit 3
    fi
    for p in 6817 6818; do
        if port_taken "$p"; then
            echo "slurm_cluster: port $p is taken (another Slurm runs" \
                "here)" >&2
            exit 3
        fi
    done
}

# Whether a TCP port listens on this host (/proc/net/tcp{,6}, state 0A).
port_taken() {
    hex=$(printf '%04X' "$1")
    cat /proc/net/tcp /proc/net/tcp6 2>/dev/null |
        awk -v h=":$hex" '$2 ~ h"$" && $4 == "0A" { f = 1 } END { exit !f }'
}

write_conf() { # dir host cpus mem
    cat >"$1/slurm.conf" <<EOF
# written by tools/slurm_cluster.sh: a one-node cluster for tests
ClusterName=swashgap
SlurmctldHost=$2(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$1/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$1/state
SlurmdSpoolDir=$1/spool
SlurmctldPidFile=$1/slurmctld.pid
SlurmdPidFile=$1/slurmd.pid
SlurmctldLogFile=$1/slurmctld.log
SlurmdLogFile=$1/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$1/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=$2 NodeAddr=127.0.0.1 CPUs=$3 Sockets=1 CoresPerSocket=$3 ThreadsPerCore=1 RealMemory=$4 State=UNKNOWN
PartitionName=debug Nodes=$2 Default=YES MaxTime=INFINITE State=UP
EOF
}

# Kills the daemon whose PID file is $1 and waits up to 15 s for it.
stop_one() {
    [ -s "$1" ] || return 0
    pid=$(cat "$1")
    if kill "$pid" 2>/dev/null; then
        n=0
        while kill -0 "$pid" 2>/dev/null; do
            n=$((n + 1))
            if [ $n -ge 150 ]; then
                kill -9 "$pid" 2>/dev/null || true
                break
            fi
            sleep 0.1
        done
    fi
    rm -f "$1"
}

stop() {
    dir=$1
    stop_one "$dir/slurmd.pid"
    stop_one "$dir/slurmctld.pid"
    stop_one "$dir/munge/munged.pid"
    if [ -f "$CURRENT" ] && [ "$(cat "$CURRENT")" = "$dir" ]; then
        rm -f "$CURRENT"
    fi
}

dump_logs() {
    for f in "$1/munge/munged.log" "$1/slurmctld.log" "$1/slurmd.log"; do
        [ -f "$f" ] || continue
        echo "---- $f (last lines) ----" >&2
        tail -n 30 "$f" >&2
    done
}

start() {
    dir=$1
    cpus=${2:-$(nproc)}
    host=$(hostname -s)
    mem=$(awk '/^MemTotal:/ { m = int($2 / 1024) - 512;
        print (m > 256 ? m : 256) }' /proc/meminfo)
    if [ -s "$CURRENT" ] && [ -d "$(cat "$CURRENT")" ]; then
        echo "slurm_cluster: stopping the cluster left in $(cat "$CURRENT")" >&2
        stop "$(cat "$CURRENT")"
    fi
    check
    mkdir -p "$dir/munge" "$dir/state" "$dir/spool"
    # munged wants every folder on its socket's path searchable by all
    chmod 755 "$dir"
    chown munge:munge "$dir/munge"
    chmod 755 "$dir/munge"
    head -c 1024 /dev/urandom >"$dir/munge/munge.key"
    chown munge:munge "$dir/munge/munge.key"
    chmod 400 "$dir/munge/munge.key"
    write_conf "$dir" "$host" "$cpus" "$mem"
    echo "$dir" >"$CURRENT"
    setpriv --reuid=munge --regid=munge --init-groups munged \
        --key-file="$dir/munge/munge.key" \
        --socket="$dir/munge/munge.socket" \
        --pid-file="$dir/munge/munged.pid" \
        --log-file="$dir/munge/munged.log" \
        --seed-file="$dir/munge/munged.seed" ||
        { dump_logs "$dir"; exit 1; }
    export SLURM_CONF="$dir/slurm.conf"
    slurmctld -f "$SLURM_CONF" || { dump_logs "$dir"; stop "$dir"; exit 1; }
    slurmd -f "$SLURM_CONF" -N "$host" ||
        { dump_logs "$dir"; stop "$dir"; exit 1; }
    n=0
    while :; do
        st=$(sinfo -h -o %t 2>/dev/null || true)
        [ "$st" = idle ] && break
        n=$((n + 1))
        if [ $n -ge 300 ]; then
            echo "slurm_cluster: the node is '$st', not idle, after 30 s" >&2
            dump_logs "$dir"
            stop "$dir"
            exit 1
        fi
        sleep 0.1
    done
}

[ $# -ge 1 ] || usage
case $1 in
start)
    [ $# -ge 2 ] || usage
    start "$2" "${3:-}"
    ;;
stop)
    [ $# -ge 2 ] || usage
    stop "$2"
    ;;
check) check ;;
*) usage ;;
esac
