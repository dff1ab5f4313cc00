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
#   3. api/examples/reference-75cc.json as it stands, this build (and the
#      baseline, if it accepts the case).
# Times are the solver's own (the result's cost.wall_total_s), split by
# body (cost.wall_time_s). Printed: the range over the rounds and the
# ratio of the medians; then the answer of this build against the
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

# run NAME BINARY CASE: one solve; appends "NAME total piston slipper
# block chamber" to $dir/times (or "NAME failed")
run() {
    if "$2" solve "$3" --max-case-seconds 0 --out "$dir/$1.json" \
        2>"$dir/$1.err"; then
        jq -r --arg n "$1" '.cost | [$n, .wall_total_s, .wall_time_s.piston,
            .wall_time_s.slipper, .wall_time_s.block, .wall_time_s.chamber]
            | @tsv' "$dir/$1.json" >>"$dir/times"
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
    run now3 "$new" "$case_now"
    run base_now3 "$old" "$case_now"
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
ratio() {
    a=$(stats "$1" 2 m)
    b=$(stats "$2" 2 m)
    if [ -n "$a" ] && [ -n "$b" ]; then
        awk -v a="$a" -v b="$b" 'BEGIN { printf "%.2fx", a / b }'
    else
        echo "n/a"
    fi
}

echo
echo "wall s over $ROUNDS rounds (the solver's own clock), baseline $BASE:"
printf "  %-40s %-24s %-24s %s\n" case baseline "this build" ratio
printf "  %-40s %-24s %-24s %s\n" "fixed case, 3 revolutions" \
    "$(stats base3 2)" "$(stats new3 2)" "$(ratio base3 new3)"
if [ "$SETTLED" = 1 ]; then
    printf "  %-40s %-24s %-24s %s\n" "fixed case, settled" \
        "$(stats base_settled 2)" "$(stats new_settled 2)" \
        "$(ratio base_settled new_settled)"
fi
printf "  %-40s %-24s %-24s %s\n" "reference case as it stands, 3 rev." \
    "$(stats base_now3 2)" "$(stats now3 2)" "$(ratio base_now3 now3)"
printf "  %-40s %-24s %-24s %s\n" "fixed case, 3 rev., careful path" \
    "" "$(stats careful3 2)" "$(ratio careful3 new3) (careful/fast)"
echo
echo "split by body, fixed case, 3 revolutions (medians, s):"
printf "  %-10s %8s %8s %8s %8s\n" "" piston slipper block chamber
for n in base3 new3 careful3; do
    printf "  %-10s %8s %8s %8s %8s\n" "$n" "$(stats $n 3 f)" \
        "$(stats $n 4 f)" "$(stats $n 5 f)" "$(stats $n 6 f)"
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
