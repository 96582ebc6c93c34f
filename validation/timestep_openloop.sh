#!/bin/sh
# Time-step convergence of the open-loop phenomena (issue 12 item 3): Fig. 8's limit cycle
# (pitch amplitude, frequency) and Fig. 7's growth (the record's damping ratio and
# frequency) in dual time with 16, 32, 64 and 128 steps per pitch period, against the
# explicit five-stage Runge-Kutta run of the same case (the paper's scheme, the
# time-accurate reference). Long: the explicit runs take 5 to 15 minutes each on one core.
#
#   validation/timestep_openloop.sh [BUILD_DIR]     run (default BUILD_DIR ../build-release)
#   validation/timestep_openloop.sh --report        print the table of existing results
#   TS_SETS="--set openloop.dual_orders=3 --set openloop.dual_max_inner=400" TS_TAG=o3 ...
#
# Results in validation/results/timestep_openloop/<case>_<n or explicit><tag>/summary.txt.
set -eu
cd "$(dirname "$0")"
report_only=0
if [ "${1:-}" = "--report" ]; then report_only=1; shift; fi
build=${1:-../build-release}
sets=${TS_SETS:-}
tag=${TS_TAG:-}
steps=${TS_STEPS:-"16 32 64 128"}
cases=${TS_CASES:-"fig08_naca0012_lco fig07_naca64a006_2dof"}
out=results/timestep_openloop
mkdir -p "$out"

if [ $report_only -eq 0 ]; then
  exe=$build/aeroserv
  [ -x "$exe" ] || { echo "no $exe: build first (cmake --build $build)"; exit 1; }
  for c in $cases; do
    for n in $steps explicit; do
      d="$out/${c}_$n$tag"
      if [ "$n" = explicit ]; then
        [ -n "$tag" ] && continue # the explicit run has no inner iterations
        a="--set openloop.scheme=explicit"
      else
        a="--set openloop.scheme=dual --set openloop.steps_per_period=$n $sets"
      fi
      # shellcheck disable=SC2086
      "$exe" openloop "../cases/$c.ini" $a --no-png --quiet --output "$d" || { echo "$c $n failed"; exit 1; }
      rm -f "$d"/*.vtu
    done
  done
fi

# amplitude, zeta and omega/omega_alpha of a summary's response line
resp() {
  sed -n 's/^  response *\(.*\)$/\1/p' "$1" | awk '{
    amp = ""; z = ""; w = "";
    for (i = 1; i <= NF; i++) {
      if ($i == "amplitude") amp = $(i + 1);
      if ($i == "zeta") { z = $(i + 1); sub(/,$/, "", z) }
      if ($i == "omega/omega_alpha") w = $(i + 1);
    }
    print (amp == "" ? "-" : amp), (z == "" ? "-" : z), (w == "" ? "-" : w) }'
}
for c in $cases; do
  ref="$out/${c}_explicit/summary.txt"
  echo "$c (against the explicit run):"
  printf '  %-12s %-14s %-12s %-12s %-22s %s\n' "steps/period" "amplitude deg" "zeta" "omega/w_a" "vs explicit (amp, w)" "inner iterations"
  for n in $steps explicit; do
    f="$out/${c}_$n$tag/summary.txt"
    [ "$n" = explicit ] && f=$ref
    [ -f "$f" ] || { printf '  %-12s (not run)\n' "$n"; continue; }
    set -- $(resp "$f"); amp=$1 z=$2 w=$3
    d="-"
    if [ -f "$ref" ] && [ "$n" != explicit ]; then
      set -- $(resp "$ref")
      d=$(awk -v a="$amp" -v b="$1" -v w="$w" -v v="$3" 'BEGIN {
        da = (a == "-" || b == "-") ? "-" : sprintf("%+.2f%%", 100 * (a - b) / b);
        dw = (w == "-" || v == "-") ? "-" : sprintf("%+.2f%%", 100 * (w - v) / v);
        print da ", " dw }')
    fi
    it=$(sed -n 's/^  scheme .*, \([0-9.]* inner iterations per step on average\).*(\(.*\))$/\1 (\2)/p' "$f")
    printf '  %-12s %-14s %-12s %-12s %-22s %s\n' "$n" "$amp" "$z" "$w" "$d" "${it:-explicit RK5}"
  done
done
