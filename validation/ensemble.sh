#!/bin/sh
# Closed-loop ensembles of the main demo (issue 12 item 3): N learning-excitation seeds at
# 8 and at 16 flow steps per T_e, with the demo's cutoff (0.9 pi/T_e) or another
# (ENS_SETS), and the comparison of the two ensembles: the difference of the means of the
# last-period amplitude and of the time to halve against their combined standard error.
# Long: about N x 2 to 6 minutes per flow step on one core; under mpirun (ENS_NP = 2) the
# seeds are spread over the ranks.
#
#   validation/ensemble.sh [BUILD_DIR]             run (default BUILD_DIR ../build-release)
#   validation/ensemble.sh --report                print the comparison of existing results
#   ENS_SEEDS=10 ENS_NP=2 ENS_SETS="--set control.cutoff_fraction=1.2" ENS_TAG=demo_c12 \
#     validation/ensemble.sh
#   ENS_CASE=fig13_beta2 ENS_TAG=fig13_beta2 ENS_STEPS=case validation/ensemble.sh
#                          another case of cases/ (ENS_CASE); ENS_STEPS "case": the flow
#                          steps per T_e the case file sets (8 unless it says otherwise)
#   validation/ensemble.sh --figs [BUILD_DIR]  the six closed-loop cases of Figs 12-17 that
#                          way (tags fig12_beta4_fail ... fig17_eta075, steps "case"), then
#                          the table of all six
#
# Results in validation/results/ensemble/<tag>_<steps>/: summary.txt, ensemble_runs.csv,
# ensemble_envelope.csv, ensemble.png (the per-seed directories are removed unless
# ENS_KEEP=1).
set -eu
cd "$(dirname "$0")"
report_only=0
if [ "${1:-}" = "--figs" ]; then
  shift
  for c in fig12_beta4_fail fig13_beta2 fig14_te08 fig15_naca0012 fig16_hinge085 fig17_eta075; do
    ENS_CASE=$c ENS_TAG=$c ENS_STEPS=case sh ./ensemble.sh "$@" | tail -1
  done
  exit 0
fi
if [ "${1:-}" = "--report" ]; then report_only=1; shift; fi
build=${1:-../build-release}
seeds=${ENS_SEEDS:-10}
np=${ENS_NP:-1}
case=${ENS_CASE:-demo_suppression}
tag=${ENS_TAG:-demo}
sets=${ENS_SETS:-}
steps=${ENS_STEPS:-"8 16"}
out=results/ensemble

if [ $report_only -eq 0 ]; then
  exe=$build/aeroserv
  [ -x "$exe" ] || { echo "no $exe: build first (cmake --build $build)"; exit 1; }
  run=""
  if [ "$np" -gt 1 ]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    run="mpirun -np $np"
  fi
  for n in $steps; do
    d="$out/${tag}_$n"
    rm -rf "$d"
    # shellcheck disable=SC2086
    step_set="--set control.steps_per_sample=$n"
    [ "$n" = case ] && step_set=""
    $run "$exe" closedloop "../cases/$case.ini" $sets $step_set \
      --seeds "$seeds" --output "$d" > "$d.log" 2>&1 || { tail -20 "$d.log"; exit 1; }
    mv "$d.log" "$d/run.log"
    [ "${ENS_KEEP:-0}" = 1 ] || rm -rf "$d"/seed_* "$d"/open_loop
  done
fi

# mean and standard error of a column of ensemble_runs.csv (rows with value >= 0)
stats() {
  awk -F, -v c="$2" 'NR > 1 && $c >= 0 { x[++n] = $c; s += $c }
    END { if (n == 0) { print "none 0 0"; exit } m = s / n; v = 0; for (i = 1; i <= n; i++) v += (x[i] - m) ^ 2;
          se = n > 1 ? sqrt(v / (n - 1) / n) : 0; printf "%.4f %.4f %d\n", m, se, n }' "$1"
}
printf '%-14s %6s %-28s %-22s %-22s %s\n' "ensemble" "seeds" "verdicts (supp/not/und/fail)" "last period (deg)" \
  "time to halve" "unconverged steps"
prev=""
for n in $steps; do
  f="$out/${tag}_$n/ensemble_runs.csv"
  [ -f "$f" ] || { echo "no $f"; continue; }
  v=$(awk -F, 'NR > 1 { k[$2]++ } END { printf "%d/%d/%d/%d", k["suppressed"], k["not suppressed"], k["undecided"], k["failed"] }' "$f")
  set -- $(stats "$f" 5); le="$1 +- $2"
  set -- $(stats "$f" 6); th="$1 +- $2 ($3)"
  u=$(awk -F, 'NR > 1 { u += $8; s += $9 } END { printf "%d of %d", u, s }' "$f")
  printf '%-14s %6s %-28s %-22s %-22s %s\n' "${tag}_$n" "$(($(wc -l < "$f") - 1))" "$v" "$le" "$th" "$u"
  if [ -n "$prev" ]; then
    for col in 5 6; do
      set -- $(stats "$prev" $col); m1=$1 s1=$2
      set -- $(stats "$f" $col); m2=$1 s2=$2
      awk -v a="$m1" -v sa="$s1" -v b="$m2" -v sb="$s2" -v c="$col" 'BEGIN {
        d = b - a; s = sqrt(sa * sa + sb * sb);
        printf "  %s: difference of the means %.4f, combined standard error %.4f: %.2f standard errors\n",
          (c == 5 ? "last period" : "time to halve"), d, s, (s > 0 ? (d < 0 ? -d : d) / s : 0) }'
    done
  fi
  prev=$f
done
