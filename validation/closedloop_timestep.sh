#!/bin/sh
# The closed loop in the time-step limit (issue 11): each of the paper's closed-loop cases
# (closed loop only) at its case file's flow step and at a finer one, and optionally with
# the paper's explicit five-stage Runge-Kutta scheme; one table of the pitch envelope
# (before the disturbance, first period after, last period), the time to halve and the
# verdict. Long: 3 to 10 minutes per run on one core, the explicit runs about 30.
#
#   validation/closedloop_timestep.sh [BUILD_DIR]        run (default BUILD_DIR ../build-release)
#   validation/closedloop_timestep.sh --report           print the table of the existing results
#   CL_CASES="demo_suppression fig13_beta2" CL_FACTORS="1 2" CL_EXPLICIT="fig13_beta2" \
#     CL_SETS="--set control.cutoff_fraction=1.2" CL_TAG=c12 validation/closedloop_timestep.sh
#
# CL_FACTORS: multiples of the case's steps_per_sample (default "1 2"; "" none); CL_EXPLICIT: the
# cases also run with scheme = explicit (steps from the CFL number; default none);
# CL_SETS: extra --set options for every run; CL_TAG: a suffix of the result folders.
# Results in validation/results/timestep/<case>[_<tag>]_<n>/ (n = steps per sample, or
# "explicit"): summary.txt and closedloop_samples.csv (closedloop_steps.csv with
# CL_KEEP_STEPS=1).
set -eu
cd "$(dirname "$0")"
report_only=0
if [ "${1:-}" = "--report" ]; then report_only=1; shift; fi
build=${1:-../build-release}
cases=${CL_CASES:-"demo_suppression fig12_beta4_fail fig13_beta2 fig14_te08 fig15_naca0012 fig16_hinge085"}
factors=${CL_FACTORS-"1 2"}
explicit=${CL_EXPLICIT:-}
sets=${CL_SETS:-}
tag=${CL_TAG:+_$CL_TAG}
out=results/timestep
mkdir -p "$out"

nps_of() { awk -F= '/^steps_per_sample/ { gsub(/ /, "", $2); print $2 }' "../cases/$1.ini"; }

run_one() { # case label extra-sets...
  c=$1 label=$2; shift 2
  d="$out/$c${tag}_$label"
  mkdir -p "$d"
  echo "closedloop_timestep: $c ($label)$sets $*" >&2
  # shellcheck disable=SC2086
  "$build/aeroserv" closedloop "../cases/$c.ini" --quiet --no-png --output "$d" \
    --set control.compare_open_loop=false $sets "$@" > "$d/run.log" 2>&1 || echo "  failed: see $d/run.log" >&2
  [ -s "$d/run.log" ] || rm -f "$d/run.log"
  # the per-step file of an explicit run has a million rows: kept only on request
  [ "${CL_KEEP_STEPS:-0}" = 1 ] || rm -f "$d/closedloop_steps.csv"
}

if [ $report_only -eq 0 ]; then
  [ -x "$build/aeroserv" ] || { echo "no $build/aeroserv: build first (cmake --build $build)" >&2; exit 1; }
  for c in $cases; do
    n0=$(nps_of "$c")
    for f in $factors; do run_one "$c" $((n0 * f)) --set control.steps_per_sample=$((n0 * f)); done
    for e in $explicit; do
      if [ "$e" = "$c" ]; then run_one "$c" explicit --set control.scheme=explicit --set control.steps_per_sample=0; fi
    done
  done
fi

printf "%-28s %9s %8s %8s %8s %9s %s\n" "case" "steps/T_e" "before" "after" "last" "halved" "verdict (pitch amplitude, deg; halved after pitch periods)"
for d in "$out"/*/; do
  s="$d/summary.txt"
  [ -f "$s" ] || continue
  awk -v name="$(basename "$d")" '
    /^  sampling / { n = $6 }
    /^  closed loop  / { b = $3; a = $4; l = $5; h = $6 == "not" ? "-" : $6 }
    /^  verdict / { v = $0; sub(/^  verdict +/, "", v) }
    /^  dual time / { for (i = 3; i <= NF; i++) if ($(i + 1) == "inner") { it = $i; break } }
    END { printf "%-28s %9s %8s %8s %8s %9s %s%s\n", name, n, b, a, l, h, v, it != "" ? sprintf(" (%s inner it./step)", it) : "" }' "$s"
done
