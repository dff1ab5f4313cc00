#!/bin/sh
# Installs the Debian packages that swashgap's build, tests and service need
# (clang and libclang-rt-14-dev: libFuzzer, for make fuzz and make test;
# munge and Slurm for the one-node cluster of the Slurm executor's tests,
# tools/slurm_cluster.sh; nothing of theirs starts by itself here;
# stress-ng for make test-loaded).
# As root it runs apt-get for whatever is missing; otherwise it prints the
# exact command and fails, so that a build never starts half-equipped.
# Usage: tools/deps.sh [--check]   (--check: only report, never install)
set -eu

PKGS="build-essential pkg-config libsundials-dev libsuitesparse-dev \
libmicrohttpd-dev libcjson-dev libsqlite3-dev sqlite3 libcurl4-openssl-dev \
libsodium-dev check wrk chromium nodejs npm curl clang libclang-rt-14-dev \
munge slurmctld slurmd slurm-client jq stress-ng"

missing=""
for p in $PKGS; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed'
    then
        missing="$missing $p"
    fi
done
# A machine that already has Node.js and npm from elsewhere needs neither
# Debian package: the build only needs the commands.
if command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; then
    missing=$(printf '%s\n' $missing | grep -vx -e nodejs -e npm | tr '\n' ' ')
fi
missing=$(echo $missing)
[ -z "$missing" ] && exit 0

if [ "${1:-}" = "--check" ]; then
    echo "missing packages: $missing"
    exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
    echo "swashgap needs these Debian packages; run as root:" >&2
    echo "  apt-get install -y $missing" >&2
    exit 1
fi
echo "installing:$missing"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends $missing
