#!/bin/sh
# aeroserv closedloop --seeds: a 3-seed ensemble on a coarse mesh writes one directory per
# seed and the ensemble's tables, plot and summary; each seed's run is the single run of
# that seed; the statistics are those of the runs table; bad use is refused.
#   test_closedloop_seeds.sh exe workdir srcdir shareddata            one process
#   test_closedloop_seeds.sh exe workdir srcdir shareddata mpiexec    and mpirun -np 2: the
#                                                                     same tables (CMake
#                                                                     registers it with MPI)
# No wall-clock time is asserted.
set -eu
exe=$1 work=$2 src=$3
mpiexec=${5:-}
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
small="--set mesh.n_surface=48 --set mesh.n_layers=12 --set mesh.first_height=0.02 --set steady.orders=5"
# 96 samples of 4 steps: learning 24, the disturbance at 72, 4.8 pitch periods after it
short="--set control.samples=96 --set control.steps_per_sample=4 --set control.dual_max_inner=20 --set control.dual_orders=2"
case="$src/cases/fig13_beta2.ini"

"$exe" closedloop "$case" $small $short --set control.seed=5 --seeds 3 --output "$work/e" > "$work/e.txt" 2> "$work/e.err" \
  || { cat "$work/e.err"; fail "ensemble exit status"; }
for s in 5 6 7; do
  for f in closedloop_samples.csv closedloop_steps.csv summary.txt; do [ -s "$work/e/seed_$s/$f" ] || fail "no seed_$s/$f"; done
  grep -q "(seed $s)" "$work/e/seed_$s/summary.txt" || fail "seed_$s/summary.txt is not of seed $s"
done
[ -e "$work/e/seed_4" ] || [ -e "$work/e/seed_8" ] && fail "a seed outside 5..7"
for f in ensemble_runs.csv ensemble_envelope.csv summary.txt open_loop/closedloop_steps.csv; do
  [ -s "$work/e/$f" ] || fail "no $f"
done
if command -v gnuplot >/dev/null; then
  head -c 8 "$work/e/ensemble.png" | od -An -c | grep -q "P   N   G" || fail "ensemble.png is not a PNG"
fi
ls -R "$work/e" | grep -q tmp && fail "temporary file left"
runs="$work/e/ensemble_runs.csv"
head -1 "$runs" | grep -qx "seed,verdict,before_deg,first_period_after_deg,last_period_deg,t_half_periods,beta_peak_deg,unconverged_steps,steps,inner_per_step,wall_s,halved_steps" \
  || fail "runs header: $(head -1 "$runs")"
[ "$(awk -F, 'NR>1 {printf "%s ", $1}' "$runs")" = "5 6 7 " ] || fail "runs rows: $(awk -F, 'NR>1 {printf "%s ", $1}' "$runs")"
# the seeds excite differently: three different learning commands
[ "$(for s in 5 6 7; do sed -n 3p "$work/e/seed_$s/closedloop_samples.csv" | cut -d, -f8; done | sort -u | wc -l)" -eq 3 ] \
  || fail "the seeds give the same excitation"
# seed 6 of the ensemble is the single run of seed 6 (its CSV byte for byte)
"$exe" closedloop "$case" $small $short --set control.seed=6 --set control.compare_open_loop=false --no-png --quiet \
  --output "$work/one"
for f in closedloop_samples.csv closedloop_steps.csv; do
  cmp -s "$work/one/$f" "$work/e/seed_6/$f" || fail "seed_6/$f differs from the single run of seed 6"
done
# the single run's amplitudes are the runs table's row
a=$(awk '/^  closed loop /{print $3, $4, $5}' "$work/one/summary.txt")
b=$(awk -F, '$1==6 {printf "%.4f %.4f %.4f", $3, $4, $5}' "$runs")
[ "$a" = "$b" ] || fail "seed 6: summary '$a', runs table '$b'"
# the open loop is the single run's open loop (no seed in it: the flap is held)
"$exe" closedloop "$case" $small $short --no-png --quiet --output "$work/cmp"
n1=$(head -1 "$work/e/open_loop/closedloop_steps.csv" | awk -F, '{print NF}')
paste -d, "$work/e/open_loop/closedloop_steps.csv" "$work/cmp/closedloop_steps.csv" \
  | awk -F, -v n1="$n1" 'NR>1 && $5 != $(n1 + 11) {bad=1} END {exit bad}' || fail "the ensemble's open loop differs from the single run's"
# the summary: verdicts add up to 3, the mean of the last period is the runs table's,
# the envelope's mean of a period is the mean of its seeds' columns
grep -q "an ensemble of 3 seeds (5 to 7)" "$work/e/summary.txt" || fail "summary title"
awk '/^  verdicts/ {n = $2 + $4 + $7 + $9} END {exit n != 3}' "$work/e/summary.txt" || fail "verdicts do not add up to 3"
m1=$(awk '/^  last period / {print $3}' "$work/e/summary.txt")
m2=$(awk -F, 'NR>1 {s += $5; n++} END {printf "%.4f", s / n}' "$runs")
[ "$m1" = "$m2" ] || fail "mean of the last period: summary $m1, table $m2"
se=$(awk '/^  last period / {printf "%.4f", $5}' "$work/e/summary.txt")
se2=$(awk -F, 'NR>1 {x[NR] = $5; s += $5; n++} END {m = s / n; for (i in x) v += (x[i] - m)^2; printf "%.4f", sqrt(v / (n - 1) / n)}' "$runs")
[ "$se" = "$se2" ] || fail "standard error of the last period: summary $se, table $se2"
awk -F, 'NR>1 && $2 != "" {m = ($7 + $8 + $9) / 3; if (m - $2 > 1e-6 || $2 - m > 1e-6) bad=1} END {exit bad}' \
  "$work/e/ensemble_envelope.csv" || fail "envelope mean is not the mean of the seeds"
cmp -s "$work/e.txt" /dev/null && fail "nothing printed"
for s in 5 6 7; do grep -q "^  seed $s " "$work/e.txt" || fail "no line for seed $s"; done
# unconverged steps: counted over the seeds, warned per seed
n=$(sed -n 's/.*; \([0-9]*\) of [0-9]* steps stopped at the cap unconverged (all seeds)$/\1/p' "$work/e/summary.txt")
n2=$(awk -F, 'NR>1 {s += $8} END {print s}' "$runs")
[ "$n" = "$n2" ] || fail "unconverged steps: summary '$n', table '$n2'"
[ "$n" -eq 0 ] || grep -q "warning: seed .* stopped at the inner-iteration cap" "$work/e.err" || fail "no warning"

# bad use: --seeds 0, --seeds with another command, with a restart
rc=0; "$exe" closedloop "$case" --seeds 0 2> "$work/b1.err" || rc=$?
[ $rc -eq 2 ] && grep -q "seeds needs a count from 1 to 100000 (got '0')" "$work/b1.err" || fail "--seeds 0"
rc=0; "$exe" steady "$case" --seeds 2 2> "$work/b2.err" || rc=$?
[ $rc -eq 2 ] && grep -q "seeds is an option of aeroserv closedloop" "$work/b2.err" || fail "--seeds on steady"
rc=0; "$exe" closedloop "$case" $small --seeds 2 --set control.restart=x.checkpoint --output "$work/b3" 2> "$work/b3.err" || rc=$?
[ $rc -eq 1 ] && grep -q "control\] restart = x.checkpoint: --seeds runs every seed from the start" "$work/b3.err" \
  || { cat "$work/b3.err"; fail "--seeds with a restart"; }

if [ -n "$mpiexec" ]; then
  if ! [ -x "$mpiexec" ] && ! command -v "$mpiexec" >/dev/null 2>&1; then echo "SKIP (MPI part): $mpiexec not found"; exit 0; fi
  if command -v ldd >/dev/null 2>&1 && ! ldd "$exe" | grep -q libmpi; then echo "SKIP (MPI part): not built with MPI"; exit 0; fi
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  "$mpiexec" -np 2 "$exe" closedloop "$case" $small $short --set control.seed=5 --seeds 3 --no-png --output "$work/m" \
    > "$work/m.txt" 2> "$work/m.err" || { cat "$work/m.err"; fail "mpirun -np 2 ensemble"; }
  grep -q "over MPI ranks" "$work/m/summary.txt" || fail "not spread over MPI ranks"
  cut -d, -f1-10 "$runs" > "$work/r1"; cut -d, -f1-10 "$work/m/ensemble_runs.csv" > "$work/r2"
  cmp -s "$work/r1" "$work/r2" || { diff "$work/r1" "$work/r2"; fail "MPI runs table differs"; }
  cmp -s "$work/e/ensemble_envelope.csv" "$work/m/ensemble_envelope.csv" || fail "MPI envelope differs"
  for s in 5 6 7; do cmp -s "$work/e/seed_$s/closedloop_steps.csv" "$work/m/seed_$s/closedloop_steps.csv" || fail "MPI seed $s"; done
  # one run under mpirun: refused
  rc=0; "$mpiexec" -np 2 "$exe" closedloop "$case" $small $short --no-png --output "$work/m1" 2> "$work/m1.err" || rc=$?
  [ $rc -ne 0 ] && grep -q "closedloop under mpirun: give --seeds N" "$work/m1.err" || { cat "$work/m1.err"; fail "one run under mpirun"; }
  echo "MPI ensemble: the same tables as one process"
fi
echo "ensemble: $(grep '^  verdicts' "$work/e/summary.txt")"
