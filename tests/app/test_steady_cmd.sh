#!/bin/sh
# aeroserv steady: short runs on a small mesh (outputs and their numbers, exit codes),
# bad input, and no progress display when standard error is not a terminal.
set -eu
exe=$1 work=$2 src=$3 shared=$4
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
# nothing but a missing-gnuplot warning may appear on standard error
small="--set mesh.n_surface=64 --set mesh.n_layers=16 --set mesh.first_height=0.02"

# the paper's Fig. 4 case (NACA 0012, M 0.8, alpha 0) on a small mesh, 6 orders
rc=0
"$exe" steady "$src/cases/naca0012_steady_m080.ini" $small --set steady.orders=6 \
   --output "$work/a" > "$work/a.txt" 2> "$work/a.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/a.err"; fail "converged run exit status $rc"; }
grep -v "gnuplot not found" "$work/a.err" | grep -q . && { cat "$work/a.err"; fail "output on stderr (progress off a terminal?)"; }
for f in steady_history.csv wall_cp.csv flow.vtu summary.txt; do [ -s "$work/a/$f" ] || fail "no $f"; done
if command -v gnuplot >/dev/null; then
  head -c 8 "$work/a/cp.png" | od -An -c | grep -q "P   N   G" || fail "cp.png is not a PNG"
fi
ls "$work/a" | grep -q tmp && fail "temporary file left"
grep -q "iterations .*(converged)" "$work/a.txt" || fail "not converged"
cmp -s "$work/a/summary.txt" "$work/a.txt" && fail "stdout should add the results line"
grep -q "^  Cl " "$work/a/summary.txt" || fail "summary.txt has no Cl"
# symmetric section at alpha 0: no lift, no moment; drag from the shocks
awk '/^  Cl /{v=$2+0; if (v<0) v=-v; ok=(v<1e-8)} END{exit !ok}' "$work/a.txt" || fail "|Cl| >= 1e-8"
awk '/^  Cm /{v=$2+0; if (v<0) v=-v; ok=(v<1e-8)} END{exit !ok}' "$work/a.txt" || fail "|Cm| >= 1e-8"
awk '/^  Cd /{v=$2+0; ok=(v>0.002 && v<0.05)} END{exit !ok}' "$work/a.txt" || fail "Cd not sensible"
awk '/^  Cp\* /{v=$2+0; ok=(v>-0.4347 && v<-0.4346)} END{exit !ok}' "$work/a.txt" || fail "Cp* for M 0.8"
# a shock near mid-chord on both surfaces, at the same place
up=$(awk '/^  shock upper/{print $3}' "$work/a.txt"); lo=$(awk '/^  shock lower/{print $3}' "$work/a.txt")
[ "$up" = "$lo" ] || fail "shocks differ: $up $lo"
awk -v x="$up" 'BEGIN{exit !(x>0.35 && x<0.65)}' || fail "shock at $up"
# files and their columns
[ "$(head -1 "$work/a/steady_history.csv")" = "iter,orders,cl,cd,cm" ] || fail "history header"
[ "$(head -1 "$work/a/wall_cp.csv")" = "index,x,y,cp" ] || fail "wall_cp header"
[ "$(wc -l < "$work/a/wall_cp.csv")" -eq 65 ] || fail "wall_cp rows"
tail -1 "$work/a/steady_history.csv" | awk -F, '{exit !($2>=6)}' || fail "last history row below 6 orders"
# stagnation point at the leading edge: Cp near 1 + M^2/4
awk -F, 'NR>1 && $4>m {m=$4} END{exit !(m>1.0 && m<1.2)}' "$work/a/wall_cp.csv" || fail "no stagnation Cp"
grep -q "<VTKFile" "$work/a/flow.vtu" || fail "flow.vtu"

# iteration limit: exit status 3, outputs still written; progress forced on
rc=0
"$exe" steady $small --set steady.max_iter=60 --set steady.progress_every=20 --set output.progress=always \
   --no-png --output "$work/b" > "$work/b.txt" 2> "$work/b.err" || rc=$?
[ $rc -eq 3 ] || fail "not converged: exit status $rc, want 3"
grep -q "NOT converged" "$work/b.txt" || fail "summary says converged"
[ -s "$work/b/wall_cp.csv" ] || fail "no wall_cp.csv after the iteration limit"
[ "$(wc -l < "$work/b/steady_history.csv")" -eq 4 ] || fail "history rows (20, 40, 60)"
grep -q "iter 20 " "$work/b.err" || fail "progress = always shows nothing"

# subsonic: no shock; --quiet prints nothing
"$exe" steady $small --set flow.mach=0.5 --set steady.orders=4 --no-png --quiet --output "$work/c" > "$work/c.txt"
[ -s "$work/c.txt" ] && fail "--quiet printed"
grep -q "shock upper    none" "$work/c/summary.txt" || fail "subsonic shock"

# bad input: file, line, key and value named; exit status 1
printf '[case]\nname = bad\n[flow]\nmach = 6\n' > "$work/bad.ini"
rc=0; "$exe" steady "$work/bad.ini" --output "$work/bad" 2> "$work/bad.err" || rc=$?
[ $rc -eq 1 ] || fail "M = 6: exit status $rc"
grep -q "bad.ini:4: \[flow\] mach = 6: out of range" "$work/bad.err" || { cat "$work/bad.err"; fail "M = 6 message"; }
# a value the case accepts but the solver refuses: named with its origin
printf '[steady]\ncfl_start = 100\ncfl_max = 10\n' > "$work/bad2.ini"
rc=0; "$exe" steady "$work/bad2.ini" $small --output "$work/bad" 2> "$work/bad2.err" || rc=$?
[ $rc -eq 1 ] || fail "cfl_max < cfl_start: exit status $rc"
grep -q "bad2.ini:3: \[steady\] cfl_max = 10: refused: steady: LU-SGS" "$work/bad2.err" || { cat "$work/bad2.err"; fail "refusal message"; }
rc=0; "$exe" steady --set mesh.n_surface=12 --output "$work/bad" 2> "$work/bad3.err" || rc=$?
[ $rc -eq 1 ] || fail "n_surface = 12: exit status $rc"
grep -q "command line: \[mesh\] n_surface = 12: out of range \[16, 1000000\]" "$work/bad3.err" || { cat "$work/bad3.err"; fail "range message"; }
echo "aeroserv steady tests passed"
