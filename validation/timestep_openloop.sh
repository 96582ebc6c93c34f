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
# Results in validation/results/timestep_openloop/<case>_<n or explicit><tag>/: summary.txt and
# lco.txt (max |alpha| over the last 3 periods, frequency over 5: what --report reads).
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
# from a history: max |alpha| over the last 3 periods (deg), and omega/omega_alpha from the
# upward zero crossings of alpha - mean over the last 5 periods
lco() {
  awk -F, 'NR > 1 { n++; wt[n] = $2; a[n] = $4 } END {
    T = wt[n]; amax = 0; s = 0; m = 0;
    for (i = 1; i <= n; i++) { if (wt[i] > T - 3) { v = a[i] < 0 ? -a[i] : a[i]; if (v > amax) amax = v }
                               if (wt[i] > T - 5) { s += a[i]; m++ } }
    mean = s / m; k = 0;
    for (i = 2; i <= n; i++) if (wt[i] > T - 5 && a[i - 1] - mean < 0 && a[i] - mean >= 0) {
      k++; c[k] = wt[i - 1] + (wt[i] - wt[i - 1]) * (mean - a[i - 1]) / (a[i] - a[i - 1]) }
    printf "%.4f %s\n", amax, (k > 1 ? sprintf("%.4f", (k - 1) / (c[k] - c[1])) : "-") }' "$1"
}
# the lco figures of a run: from its lco.txt, else from its history
lco_of() { if [ -f "$1/lco.txt" ]; then cat "$1/lco.txt"; else lco "$1/openloop_history.csv"; fi; }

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
      lco "$d/openloop_history.csv" > "$d/lco.txt" # kept: the history is not (.gitignore)
    done
  done
fi

for c in $cases; do
  ref="$out/${c}_explicit"
  echo "$c: the last periods of the history (max |alpha| over 3, frequency over 5) against the explicit run;"
  echo "  the classifier's reading of the whole record"
  printf '  %-12s %-10s %-10s %-18s | %-18s %-9s %-9s | %s\n' "steps/period" "max|a| deg" "omega/w_a" "vs explicit" \
    "class" "zeta" "omega/w_a" "inner iterations"
  for n in $steps explicit; do
    d="$out/${c}_$n$tag"
    [ "$n" = explicit ] && d=$ref
    [ -f "$d/summary.txt" ] || { printf '  %-12s (not run)\n' "$n"; continue; }
    set -- $(lco_of "$d"); amp=$1 w=$2
    dv="-"
    if [ -f "$ref/summary.txt" ] && [ "$n" != explicit ]; then
      set -- $(lco_of "$ref")
      dv=$(awk -v a="$amp" -v b="$1" -v w="$w" -v v="$2" 'BEGIN {
        da = sprintf("%+.2f%%", 100 * (a - b) / b);
        dw = (w == "-" || v == "-") ? "-" : sprintf("%+.2f%%", 100 * (w - v) / v);
        print da "," dw }')
    fi
    set -- $(resp "$d/summary.txt"); z=$2 wc=$3
    cls=$(sed -n 's/^  response *\([a-z() ]*\).*/\1/p' "$d/summary.txt" | sed 's/ *$//; s/ /_/g')
    it=$(sed -n 's/^  scheme .*, \([0-9.]*\) inner iterations per step.*; \([0-9]* of [0-9]*\) steps stopped.*/\1 per step, \2 at the cap/p' "$d/summary.txt")
    printf '  %-12s %-10s %-10s %-18s | %-18s %-9s %-9s | %s\n' "$n" "$amp" "$w" "$dv" "$cls" "$z" "$wc" "${it:-explicit RK5}"
  done
done
