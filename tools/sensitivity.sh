#!/bin/sh
# The reference pump's sensitivity to its estimated parameters
# (docs/validation.md): each estimate of shared/reference/reference-75cc.md
# at both ends of its range (where none is given, 15 % either side of the
# estimate; where the reference gives no estimate, as stated), everything
# else as api/examples/reference-75cc.json has it, and what each of the
# paper's six figures does. Prints a Markdown table on stdout; the runs'
# results and errors stay in the work folder.
#   [ONLY="N ..."] [TABLE_FROM=DIR] tools/sensitivity.sh [BUILD_DIR] [JOBS]
#   (default: build, 2; ONLY: those rows of the table; TABLE_FROM: the
#   table of an earlier run's folder)
# Each run is the reference case as written (the paper's protocol, three
# thermal revolutions at 0.5 deg): 1 to 3 minutes of one core each, about
# 35 runs. jq edits the case and reads the results.
set -eu
B=${1:-build}
JOBS=${2:-2}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CASE="$ROOT/api/examples/reference-75cc.json"
SW="$B/swashgap"
case "$SW" in /*) ;; *) SW="$(pwd)/$SW" ;; esac
# TABLE_FROM=DIR prints the table of an earlier run's folder, running nothing
WORK=${TABLE_FROM:-$(mktemp -d "${TMPDIR:-/tmp}/swashgap-sensitivity-XXXXXX")}
command -v jq >/dev/null || { echo "sensitivity.sh needs jq (tools/deps.sh)" >&2; exit 1; }
[ -x "$SW" ] || { echo "no $SW: run make first" >&2; exit 1; }

# name | jq filter for the low end | for the high end | what the range is
cat > "$WORK/params" <<'EOF'
piston diameter d_K 20..22 mm (R_B for 75 cm3)|.machine.piston.diameter_m=0.020|.machine.piston.diameter_m=0.022|P range
radial clearance 5..15 um|.machine.piston.clearance_m=5e-6|.machine.piston.clearance_m=15e-6|range
bushing length 30..45 mm|.machine.piston.bushing_length_m=0.030|.machine.piston.bushing_length_m=0.045|range
piston mass 0.085..0.115 kg|.machine.piston.mass_kg=0.085|.machine.piston.mass_kg=0.115|15 %
slipper mass 0.030..0.040 kg|.machine.slipper.mass_kg=0.02975|.machine.slipper.mass_kg=0.04025|15 %
slipper pocket radius 7.65..10.35 mm|.machine.slipper.pocket_radius_m=0.00765|.machine.slipper.pocket_radius_m=0.01035|15 %
slipper outer radius 12.0..13.45 mm|.machine.slipper.outer_radius_m=0.012|.machine.slipper.outer_radius_m=0.01345|15 % down; up to where neighbours touch
orifice diameter 0.85..1.15 mm|.machine.slipper.orifice_diameter_m=0.85e-3|.machine.slipper.orifice_diameter_m=1.15e-3|15 %
retainer play 25.5..34.5 um|.machine.slipper.retainer_play_m=25.5e-6|.machine.slipper.retainer_play_m=34.5e-6|15 % of this project's estimate
hold-down spring 0..50 N|.machine.slipper.hold_down_N=0|.machine.slipper.hold_down_N=50|the estimate's low end, on top of the stop
sealing lands 3.5..4.0 mm|.machine.block.sealing_land_m=[0.0315,0.035,0.044,0.0475]|.machine.block.sealing_land_m=[0.031,0.035,0.044,0.048]|the estimate .. this case
block spring 1.275..1.725 kN|.machine.block.spring_force_N=1275|.machine.block.spring_force_N=1725|15 %
spline position 48..58 mm|.machine.block.spline_position_m=0.048|.machine.block.spline_position_m=0.058|5 mm either side of the balls' mean
kidney angle 22.1..26 deg|.machine.valve_plate.kidney_angle_deg=22.1|.machine.valve_plate.kidney_angle_deg=26|15 % down; 26 is the longest that the 4 deg grooves allow
groove area 2..6 mm2|.machine.valve_plate.groove_area_m2=2e-6|.machine.valve_plate.groove_area_m2=6e-6|no estimate: half and 1.5 times
dead volume 2.55..3.45 cm3|.machine.valve_plate.dead_volume_m3=2.55e-6|.machine.valve_plate.dead_volume_m3=3.45e-6|15 %
alpha_p 1.3..2.8e-8 1/Pa|.fluid.alpha_p_1_Pa=1.3e-8|.fluid.alpha_p_1_Pa=2.8e-8|P range
conductivity 0.12..0.13 W/(m K)|.fluid.conductivity_W_mK=0.12|.fluid.conductivity_W_mK=0.13|P range
EOF

# The piston diameter keeps the displacement: R_B = 39.35 mm (21 / d_K)^2.
# The piston's length follows its bushing and stroke with the reference's
# margin (l_K = l_F + 2 R_B tan(beta) + 0.93 mm, or 65 mm if more): a longer stroke or bushing
# needs a longer piston, and l_K is an estimate (65 mm, 15 % = 55..75 mm).
# The spline stays where the reference has it, at the balls' mean position
# l_K - R_B tan(beta), which moves with them.
fix_pitch='if .machine.piston.diameter_m != 0.021 then .machine.pitch_radius_m = 0.03935 * pow(0.021 / .machine.piston.diameter_m; 2) else . end'
# Where the pitch radius leaves less room than the slipper needs (a 22 mm
# piston: 2 R_B sin(pi / z) = 24.5 mm between neighbours), the slipper
# shrinks to 0.1 mm inside half that, pocket and outer radius together.
# shellcheck disable=SC2016 # $r and $t are jq's
fix_slipper='if .machine.piston.diameter_m == 0.021 then . else (.machine.pitch_radius_m * (3.141592653589793 / .machine.pistons | sin) - 0.0001) as $r | if .machine.slipper.outer_radius_m > $r then .machine.slipper.pocket_radius_m *= $r / .machine.slipper.outer_radius_m | .machine.slipper.outer_radius_m = $r else . end end'
# shellcheck disable=SC2016
fix_length='(.machine.swash_angle_deg * 3.141592653589793 / 180 | tan) as $t | .machine.piston.length_m = ([0.065, .machine.piston.bushing_length_m + 2 * .machine.pitch_radius_m * $t + 0.00093] | max) | if .machine.piston.length_m != 0.065 or .machine.pitch_radius_m != 0.03935 then .machine.block.spline_position_m = .machine.piston.length_m - .machine.pitch_radius_m * $t else . end'

# ONLY="1 3" runs only those rows of the table (and the reference)
wanted() { [ -z "${ONLY:-}" ] || case " $ONLY " in *" $1 "*) ;; *) return 1 ;; esac; }

[ -n "${TABLE_FROM:-}" ] || {
n=0
cp "$CASE" "$WORK/run0.json"
echo 0 > "$WORK/jobs"
while IFS='|' read -r name lo hi note; do
    n=$((n + 1))
    wanted $n || continue
    jq "$lo | $fix_pitch | $fix_length | $fix_slipper" "$CASE" > "$WORK/run${n}lo.json"
    jq "$hi | $fix_pitch | $fix_length | $fix_slipper" "$CASE" > "$WORK/run${n}hi.json"
    echo "${n}lo" >> "$WORK/jobs"
    echo "${n}hi" >> "$WORK/jobs"
done < "$WORK/params"

echo "sensitivity.sh: $(wc -l < "$WORK/jobs") runs, $JOBS at a time, in $WORK" >&2
# shellcheck disable=SC2016 # expanded by the inner sh
xargs -P "$JOBS" -I{} sh -c \
    '"$0" solve "$1/run{}.json" --no-fields > "$1/run{}.out" 2> "$1/run{}.err" || true' \
    "$SW" "$WORK" < "$WORK/jobs"
}

figs='[.result.Q_Se_l_min, .result.Q_SB_l_min, .result.M_SB_Nm, .result.M_S_Nm, (.result.P_S_W / 1000), .result.M_Sx_mean_Nm]'
# four significant digits (Q_SB is a few thousandths of a l/min)
# shellcheck disable=SC2016 # jq's variables
sig='if . == 0 then 0 else (fabs | log10 | floor) as $e | pow(10; 3 - $e) as $s | (. * $s | round) / $s end'
row() { # label file
    if [ -s "$2" ]; then
        jq -r --arg l "$1" "$figs"' | map('"$sig"' | tostring) | "| \($l) | " + join(" | ") + " |"' "$2"
    else
        # the reason, without the case's path
        echo "| $1 | failed: $(tr '\n|' '  ' < "${2%.out}.err" |
            sed "s|^$WORK/run[^:]*: ||; s|^solve failed: ||" | cut -c1-200) | | | | | |"
    fi
}
echo "| case | Q_Se l/min | Q_SB l/min | M_SB N m | M_S* N m | P_S* kW | M_Sx N m |"
echo "|---|---|---|---|---|---|---|"
echo "| the paper (CASPAR) | 1.70 | 0.058 | 22.15 | 26.5 | 8.77 | 17.98 |"
row "reference-75cc.json" "$WORK/run0.out"
n=0
while IFS='|' read -r name lo hi note; do
    n=$((n + 1))
    wanted $n || continue
    lov=$(echo "$lo" | sed 's/.*=//')
    hiv=$(echo "$hi" | sed 's/.*=//')
    row "$name: $lov ($note)" "$WORK/run${n}lo.out"
    row "$name: $hiv" "$WORK/run${n}hi.out"
done < "$WORK/params"
