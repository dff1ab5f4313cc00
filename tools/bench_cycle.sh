#!/bin/sh
# The cycle's speed against the commit before issue 10 (`make bench`;
# figures, never pass/fail).
#
# The baseline is the source tree at $BASE (the last commit before issue
# 10's work), taken by `git archive` into the build directory and built
# there once (kept for later runs). Each round runs, interleaved so that
# the machine's noise hits them alike, each on one core (the solver is
# single-threaded):
#   1. the fixed case tests/bench/reference-75cc-issue10.json (the
#      reference case as it was when the issue was filed, kept here so
#      that the same case is timed before and after), three revolutions
#      by its paper protocol: the baseline, this build, and this build
#      with numerics.stepping "careful" (the slow path of this build);
#   2. with BENCH_CYCLE_SETTLED=1, the same case settled (protocol
#      "settled"): the baseline and this build. Off by default: this
#      rigid block does not settle by that protocol (docs/validation.md),
#      so the run goes to max_revolutions (20) and fails as not settled,
#      minutes a run and no result to time;
#   3. api/examples/reference-75cc.json as it stands, both builds, when
#      it differs from the fixed case (as JSON: the same keys and values
#      in another layout are the same case).
# Times: the solver's own wall clock (the result's cost.wall_total_s,
# split by body: cost.wall_time_s) and the process's CPU time (what the
# shell's `times` gives its children). Printed: the range over the rounds
# and the ratio of each round's pair; then the answer of this build against the
# baseline's and against its careful path's: the six summary figures of
# docs/validation.md and the film heights at 90 and 270 deg, relative.
# Usage: tools/bench_cycle.sh [BUILD_DIR]
#   BENCH_CYCLE_ROUNDS (3), BENCH_CYCLE_SETTLED (0)
set -eu
B=${1:-build}
ROUNDS=${BENCH_CYCLE_ROUNDS:-3}
SETTLED=${BENCH_CYCLE_SETTLED:-0}
BASE=cc09a7214618a20a5dd97997221d62aba87cc776
here=$(cd "$(dirname "$0")/.." && pwd)
case_fixed=$here/tests/bench/reference-75cc-issue10.json
case_now=$here/api/examples/reference-75cc.json
new=$here/$B/swashgap
basedir=$here/$B/bench-base
old=$basedir/build/swashgap

if [ ! -x "$old" ]; then
    echo "bench_cycle: building the baseline $BASE in $basedir"
    rm -rf "$basedir"
    mkdir -p "$basedir"
    git -C "$here" archive "$BASE" | tar -x -C "$basedir"
    make -C "$basedir" -j2 build/swashgap >"$basedir.log" 2>&1 || {
        echo "bench_cycle: the baseline does not build (see $basedir.log)"
        exit 1
    }
fi
dir=$(mktemp -d "$here/$B/bench-cycle.XXXXXX")
trap 'rm -rf "$dir"' EXIT

# derived cases: settled, and the careful path of this build
jq '.numerics.protocol = "settled"' "$case_fixed" >"$dir/settled.json"
jq '.numerics.stepping = "careful"' "$case_fixed" >"$dir/careful.json"

# CPU seconds (user + system) of this shell's children, from a file
# written by `times` (in this shell: a subshell's would count its own)
cpu() {
    awk 'NR == 2 {
        split($1, u, /[ms]/); split($2, s, /[ms]/)
        print u[1] * 60 + u[2] + s[1] * 60 + s[2] }' "$1"
}

# run NAME BINARY CASE: one solve; appends "NAME round wall cpu piston
# slipper block chamber" to $dir/times (wall and the parts by the
# solver's own clock, cpu the process's) or "NAME failed"
run() {
    times >"$dir/cpu0"
    if "$2" solve "$3" --max-case-seconds 0 --out "$dir/$1.json" \
        2>"$dir/$1.err"; then
        times >"$dir/cpu1"
        jq -r --arg n "$1" --arg r "$r" \
            --arg c "$(cpu "$dir/cpu0") $(cpu "$dir/cpu1")" '.cost |
            [$n, $r, .wall_total_s,
             ($c | split(" ") | (.[1] | tonumber) - (.[0] | tonumber)),
             .wall_time_s.piston, .wall_time_s.slipper, .wall_time_s.block,
             .wall_time_s.chamber] | @tsv' "$dir/$1.json" >>"$dir/times"
    else
        echo "$1 failed" >>"$dir/times"
        echo "bench_cycle: $1: $(tail -1 "$dir/$1.err")"
    fi
}

r=1
while [ "$r" -le "$ROUNDS" ]; do
    echo "bench_cycle: round $r of $ROUNDS"
    run base3 "$old" "$case_fixed"
    run new3 "$new" "$case_fixed"
    run careful3 "$new" "$dir/careful.json"
    if [ "$SETTLED" = 1 ]; then
        run base_settled "$old" "$dir/settled.json"
        run new_settled "$new" "$dir/settled.json"
    fi
    if [ "$(jq -cS . "$case_fixed")" = "$(jq -cS . "$case_now")" ]; then
        same=1
    else
        same=0
        run now3 "$new" "$case_now"
        run base_now3 "$old" "$case_now"
    fi
    r=$((r + 1))
done

# column C of run NAME: "lo-hi (median m)"; the median alone with "m",
# to two decimals with "f"
stats() {
    awk -v n="$1" -v c="$2" '$1 == n && $2 != "failed" {print $c}' \
        "$dir/times" | sort -g | awk -v m="${3:-}" '
        { v[NR] = $1 }
        END {
            if (NR == 0) { print m == "m" ? "" : "n/a"; exit }
            med = v[int((NR + 1) / 2)]
            if (m == "m") print med
            else if (m == "f") printf "%.2f", med
            else printf "%.1f-%.1f (median %.1f)", v[1], v[NR], med
        }'
}
# run A over run B, column C, round by round: "lo-hi (median m)x"
ratio() {
    awk -v a="$1" -v b="$2" -v c="$3" '
        $1 == a && $2 != "failed" { x[$2] = $c }
        $1 == b && $2 != "failed" { y[$2] = $c }
        END {
            for (r in x) if (r in y && y[r] > 0) v[++n] = x[r] / y[r]
            if (n == 0) { print "n/a"; exit }
            for (i = 1; i <= n; i++)
                for (j = i + 1; j <= n; j++)
                    if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
            printf "%.2f-%.2fx (median %.2fx)", v[1], v[n], v[int((n + 1) / 2)]
        }' "$dir/times"
}
row() {
    printf "  %-30s %-26s %-26s %s\n" "$1" "$2" "$3" "$4"
}

for what in "3 wall" "4 CPU"; do
    set -- $what
    echo
    echo "$2 s over $ROUNDS rounds, baseline $BASE (ratio: round by round):"
    row case baseline "this build" "ratio"
    row "fixed case, 3 revolutions" "$(stats base3 "$1")" \
        "$(stats new3 "$1")" "$(ratio base3 new3 "$1")"
    if [ "$SETTLED" = 1 ]; then
        row "fixed case, settled" "$(stats base_settled "$1")" \
            "$(stats new_settled "$1")" \
            "$(ratio base_settled new_settled "$1")"
    fi
    if [ "$same" = 1 ]; then
        echo "  (api/examples/reference-75cc.json is the fixed case)"
    else
        row "reference case as it stands" "$(stats base_now3 "$1")" \
            "$(stats now3 "$1")" "$(ratio base_now3 now3 "$1")"
    fi
    row "this build, careful path" "" "$(stats careful3 "$1")" \
        "$(ratio careful3 new3 "$1") careful/fast"
done
echo
echo "split by body, fixed case, 3 revolutions (medians, wall s):"
printf "  %-10s %8s %8s %8s %8s\n" "" piston slipper block chamber
for n in base3 new3 careful3; do
    printf "  %-10s %8s %8s %8s %8s\n" "$n" "$(stats $n 5 f)" \
        "$(stats $n 6 f)" "$(stats $n 7 f)" "$(stats $n 8 f)"
done

# the answer: six figures and film heights at 90 and 270 deg of run B
# against run A, relative to A's
answer() {
    [ -f "$dir/$1.json" ] && [ -f "$dir/$2.json" ] || {
        echo "  $2 against $1: n/a"
        return
    }
    for f in "$1" "$2"; do
        jq -r '(.result | [.Q_Se_m3_s, .Q_SB_m3_s, .M_SB_Nm, .M_S_Nm,
                .P_S_W, .M_Sx_mean_Nm] | @tsv),
            (.series as $s | ($s[] | select(.quantity == "angle_deg")
             | .data) as $a | $s[]
             | select(.quantity | test("^h_(slipper|block)[123]_m$|^h_min_piston_m$"))
             | [.quantity, .data[($a | index(90))], .data[($a | index(270))]]
             | @tsv)' "$dir/$f.json" >"$dir/$f.answer"
    done
    paste "$dir/$1.answer" "$dir/$2.answer" | awk -v a="$1" -v b="$2" '
        function rel(x, y) { return x == 0 ? 0 : (y - x) / (x < 0 ? -x : x) }
        function abs(x) { return x < 0 ? -x : x }
        NR == 1 {
            split("Q_Se Q_SB M_SB M_S* P_S* M_Sx", k, " ")
            line = ""
            for (i = 1; i <= 6; i++) {
                d = rel($i, $(i + 6))
                worst = abs(d) > worst ? abs(d) : worst
                line = line sprintf(" %s %+.2f%%", k[i], 100 * d)
            }
            print "  " b " against " a ":" line
            next
        }
        {
            d90 = rel($2, $5); d270 = rel($3, $6)
            worst = abs(d90) > worst ? abs(d90) : worst
            worst = abs(d270) > worst ? abs(d270) : worst
            h = h sprintf(" %s %+.2f/%+.2f%%", $1, 100 * d90, 100 * d270)
        }
        END {
            print "    films at 90/270 deg:" h
            printf "    largest difference %.2f %% (goal: within 1 %%)\n",
                100 * worst
        }'
}
echo
echo "the answer (the last round's runs):"
answer base3 new3
answer careful3 new3
