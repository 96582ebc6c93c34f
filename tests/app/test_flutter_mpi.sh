#!/bin/sh
# aeroserv flutter spread over processes, on the tiny mesh of test_flutter_cmd.sh and four
# Mach numbers: the results table must equal the serial one.
#   test_flutter_mpi.sh exe workdir srcdir shareddata           --shard 1/2, 2/2, --merge
#   test_flutter_mpi.sh exe workdir srcdir shareddata mpiexec   mpirun -np 2 (registered by
#                                                               CMake only when built with MPI)
# No wall-clock time is asserted.
set -eu
exe=$1 work=$2 src=$3
mpiexec=${5:-}
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
small="--set mesh.n_surface=48 --set mesh.n_layers=12 --set mesh.first_height=0.05 --set steady.orders=4"
fast="--set openloop.steps_per_period=24 --set openloop.dual_max_inner=15 --set openloop.dual_orders=2"
search="--set flutter.machs=0.5,0.6,0.7,0.75 --set flutter.u_low=1 --set flutter.u_high=3 --set flutter.tolerance=0.2 --set flutter.periods=3"
case7="$src/cases/fig07_naca64a006_2dof.ini"
# the same lines, in any order
same_lines() { sort "$1" > "$work/l1"; sort "$2" > "$work/l2"; cmp -s "$work/l1" "$work/l2"; }

if [ -n "$mpiexec" ]; then
  if ! [ -x "$mpiexec" ] && ! command -v "$mpiexec" >/dev/null 2>&1; then
    echo "SKIP (MPI part): $mpiexec not found"; exit 0
  fi
  if command -v ldd >/dev/null 2>&1 && ! ldd "$exe" | grep -q libmpi; then
    echo "SKIP (MPI part): $exe is not built with MPI (-DAEROSERV_WITH_MPI=ON and libopenmpi-dev)"; exit 0
  fi
  # Open MPI refuses root without these, and wants --oversubscribe beyond the cores
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  run_np() { "$mpiexec" -np "$@"; }
fi

"$exe" flutter "$case7" $small $fast $search --no-png --output "$work/serial" > "$work/serial.txt" \
  || fail "serial search"
ref="$work/serial/flutter_results.csv"
[ "$(wc -l < "$ref")" -eq 5 ] || fail "serial results rows"

if [ -z "$mpiexec" ]; then
  # ---- shards of a job array, then their merge ----
  for i in 1 2; do
    "$exe" flutter "$case7" $small $fast $search --no-png --shard $i/2 --output "$work/sh" > "$work/sh$i.txt" \
      || fail "shard $i/2"
  done
  [ -e "$work/sh/flutter_runs.csv" ] && fail "a shard wrote flutter_runs.csv"
  [ -e "$work/sh/flutter_results.csv" ] && fail "a shard wrote flutter_results.csv"
  # shard 1/2 has Mach indices 0 and 2, shard 2/2 indices 1 and 3
  awk -F, 'NR>1 {print $1}' "$work/sh/flutter_results.shard1of2.csv" | tr '\n' ' ' | grep -qx "0.5 0.7 " \
    || fail "shard 1/2 Mach numbers"
  awk -F, 'NR>1 {print $1}' "$work/sh/flutter_results.shard2of2.csv" | tr '\n' ' ' | grep -qx "0.6 0.75 " \
    || fail "shard 2/2 Mach numbers"
  # a merge before every shard is there: the missing Mach numbers fail, nothing is run
  mkdir -p "$work/part"; cp "$work/sh/flutter_runs.shard1of2.csv" "$work/part/"
  rc=0
  "$exe" flutter "$case7" $small $fast $search --no-png --merge --output "$work/part" > /dev/null 2> "$work/part.err" || rc=$?
  [ $rc -eq 1 ] && grep -q "M = 0.6: failed at U = 1: this run is in none of the run files" "$work/part.err" \
    || { cat "$work/part.err"; fail "merge of one shard of two"; }
  # the merge: the serial table, the serial runs (in another order), every run resumed
  "$exe" flutter "$case7" $small $fast $search --merge --output "$work/sh" > "$work/merge.txt" || fail "merge"
  cmp -s "$ref" "$work/sh/flutter_results.csv" || { diff "$ref" "$work/sh/flutter_results.csv"; fail "merged results"; }
  same_lines "$work/serial/flutter_runs.csv" "$work/sh/flutter_runs.csv" || fail "merged runs"
  n=$(($(wc -l < "$ref") - 1))
  [ "$(grep -c '(resumed)$' "$work/merge.txt")" -eq $(($(wc -l < "$work/sh/flutter_runs.csv") - 1)) ] \
    || { cat "$work/merge.txt"; fail "merge ran a run"; }
  if command -v gnuplot >/dev/null; then
    head -c 8 "$work/sh/flutter_boundary.png" | od -An -c | grep -q "P   N   G" || fail "merge: no plot"
  fi
  # merged twice: nothing added
  n1=$(wc -l < "$work/sh/flutter_runs.csv")
  "$exe" flutter "$case7" $small $fast $search --merge --no-png --quiet --output "$work/sh" || fail "second merge"
  [ "$(wc -l < "$work/sh/flutter_runs.csv")" -eq "$n1" ] || fail "second merge added runs"
  # a shard with none of the Mach numbers has nothing to do
  "$exe" flutter "$case7" $small $fast $search --shard 5/8 --output "$work/none" > "$work/none.txt" || fail "empty shard"
  grep -q "nothing to do" "$work/none.txt" || fail "empty shard message"
  # bad options
  for bad in "--shard 0/2" "--shard 3/2" "--shard 1/2x" "--shard 1/2 --merge"; do
    rc=0; "$exe" flutter $bad --output "$work/bad" 2> "$work/bad.err" || rc=$?
    [ $rc -eq 2 ] || { cat "$work/bad.err"; fail "$bad: exit status $rc"; }
  done
  rc=0; "$exe" steady --merge 2> "$work/bad.err" || rc=$?
  [ $rc -eq 2 ] && grep -q "options of aeroserv flutter" "$work/bad.err" || fail "steady --merge"
  [ -e "$work/bad" ] && fail "output directory created for bad options"
  echo "aeroserv flutter --shard/--merge tests passed ($n Mach numbers)"
  exit 0
fi

# ---- mpirun -np 2: rank 0 hands out single runs and runs too ----
rc=0
run_np 2 "$exe" flutter "$case7" $small $fast $search --no-png --output "$work/mpi" > "$work/mpi.txt" \
  2> "$work/mpi.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/mpi.err"; fail "mpirun -np 2: exit status $rc"; }
grep -q "spread over 2 MPI ranks" "$work/mpi.txt" || { cat "$work/mpi.txt"; fail "not spread over 2 ranks"; }
cmp -s "$ref" "$work/mpi/flutter_results.csv" || { diff "$ref" "$work/mpi/flutter_results.csv"; fail "MPI results"; }
same_lines "$work/serial/flutter_runs.csv" "$work/mpi/flutter_runs.csv" || fail "MPI runs"
# every run printed once, by rank 0
[ "$(grep -c ' s$\| s  ' "$work/mpi.txt")" -eq "$(grep -c ' s$\| s  ' "$work/serial.txt")" ] || fail "MPI run lines"
# a rerun under MPI: every run resumed (rank 0 feeds the earlier runs to the searches)
n1=$(wc -l < "$work/mpi/flutter_runs.csv")
run_np 2 "$exe" flutter "$case7" $small $fast $search --no-png --output "$work/mpi" > "$work/mpi2.txt" \
  || fail "MPI rerun"
[ "$(wc -l < "$work/mpi/flutter_runs.csv")" -eq "$n1" ] || fail "MPI rerun repeated a run"
[ "$(grep -c '(resumed)$' "$work/mpi2.txt")" -eq $((n1 - 1)) ] || { cat "$work/mpi2.txt"; fail "MPI resumed runs"; }
cmp -s "$ref" "$work/mpi/flutter_results.csv" || fail "MPI resumed results"
# an interrupted search (the last runs lost) continues under 3 ranks
head -n $((n1 - 6)) "$work/mpi/flutter_runs.csv" > "$work/cut.csv"; mv "$work/cut.csv" "$work/mpi/flutter_runs.csv"
run_np 3 "$exe" flutter "$case7" $small $fast $search --no-png --quiet --output "$work/mpi" 2> "$work/mpi3.err" \
  || { cat "$work/mpi3.err"; fail "MPI 3 ranks"; }
cmp -s "$ref" "$work/mpi/flutter_results.csv" || fail "MPI continued results"
same_lines "$work/serial/flutter_runs.csv" "$work/mpi/flutter_runs.csv" || fail "MPI continued runs"

# the serial search and mpirun -np 2 of the same inputs into work/NAME_s and work/NAME_m:
# identical tables
serial_vs_mpi() {
  name=$1; shift
  "$exe" flutter "$case7" $small $fast "$@" --no-png --quiet --output "$work/${name}_s" || fail "serial, $name"
  run_np 2 "$exe" flutter "$case7" $small $fast "$@" --no-png --quiet --output "$work/${name}_m" 2> "$work/$name.err" \
    || { cat "$work/$name.err"; fail "MPI, $name"; }
  cmp -s "$work/${name}_s/flutter_results.csv" "$work/${name}_m/flutter_results.csv" \
    || { diff "$work/${name}_s/flutter_results.csv" "$work/${name}_m/flutter_results.csv"; fail "MPI results, $name"; }
}
# one Mach number on 2 ranks: its runs are shared (u_low and u_high at once, then the
# refinement on whichever rank is free, from the steady state rank 0 sends)
serial_vs_mpi one --set flutter.machs=0.6 --set flutter.u_low=1 --set flutter.u_high=3 --set flutter.tolerance=0.2 \
  --set flutter.periods=3
# u_low unstable: a speculative u_high run may be done, but it is not counted (1 run)
serial_vs_mpi unst --set flutter.machs=0.6 --set flutter.u_low=2 --set flutter.u_high=3 --set flutter.periods=3
awk -F, 'NR==2 {ok = $7 == 1 && $8 ~ /^no flutter in range .unstable at u_low/} END {exit !ok}' \
  "$work/unst_m/flutter_results.csv" || { cat "$work/unst_m/flutter_results.csv"; fail "MPI, unstable u_low: table"; }

# a failed run at M = 0.05 (test_flutter_cmd.sh) does not stop M = 0.9 and 0.85
rc=0
run_np 2 "$exe" flutter "$case7" $small --set openloop.scheme=explicit --set openloop.steps_per_period=300 \
   --set openloop.start=freestream --set flutter.machs=0.05,0.9,0.85 --set flutter.u_low=0.3 --set flutter.u_high=0.33 \
   --set flutter.periods=3 --no-png --output "$work/d" > "$work/d.txt" 2> "$work/d.err" || rc=$?
[ $rc -eq 1 ] || { cat "$work/d.err"; fail "MPI breakdown: exit status $rc"; }
grep -q "M = 0.05: failed at U = 0.3: .*steps_per_period = 300: the time step .* exceeds the explicit stability limit" "$work/d.err" || { cat "$work/d.err"; fail "MPI breakdown message"; }
awk -F, 'NR==2 {if (!($1==0.05 && $8 ~ /^failed/)) bad=1} NR>2 {if (!($8 ~ /^no flutter in range/ && $7==2)) bad=1}
         END {exit bad || NR != 4}' "$work/d/flutter_results.csv" \
   || { cat "$work/d/flutter_results.csv"; fail "MPI breakdown results"; }

# a case refused: one message (from rank 0), exit status 1, no output directory
rc=0; run_np 2 "$exe" flutter --set flutter.machs=0.7,6 --output "$work/bad" 2> "$work/bad.err" || rc=$?
[ $rc -ne 0 ] || fail "MPI bad input: exit status 0"
[ "$(grep -c "machs = 0.7,6: expected" "$work/bad.err")" -eq 1 ] || { cat "$work/bad.err"; fail "MPI bad input message"; }
[ -e "$work/bad" ] && fail "MPI: output directory created for bad input"
echo "aeroserv flutter under $mpiexec -np 2 tests passed"
