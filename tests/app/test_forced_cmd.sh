#!/bin/sh
# aeroserv forced: short runs on a small mesh (pitch, flap), the history and snapshot
# files, the cycle summary, bad input, and no progress display off a terminal.
set -eu
exe=$1 work=$2 src=$3 shared=$4
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
# nothing but a missing-gnuplot warning may appear on standard error
small="--set mesh.n_surface=64 --set mesh.n_layers=16 --set mesh.first_height=0.05 --set steady.orders=5"
# the explicit scheme (the paper's) with very fast motions; dual time is checked below
expl="--set motion.scheme=explicit"

# the paper's Fig. 5 pitching case, fast: k = 10, 2 cycles of 100 steps
rc=0
"$exe" forced "$src/cases/naca0012_pitch_fig5.ini" $small $expl --set motion.k=10 --set motion.cycles=2 \
   --set motion.steps_per_cycle=100 --output "$work/a" > "$work/a.txt" 2> "$work/a.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/a.err"; fail "pitch run exit status $rc"; }
grep -v -e "gnuplot not found" -e "stopped at the inner-iteration cap" "$work/a.err" | grep -q . && { cat "$work/a.err"; fail "output on stderr (progress off a terminal?)"; }
for f in forced_history.csv summary.txt steady_history.csv; do [ -s "$work/a/$f" ] || fail "no $f"; done
for p in 0 90 180 270; do
  [ -s "$work/a/flow_phase_$p.vtu" ] || fail "no flow_phase_$p.vtu"
  [ "$(wc -l < "$work/a/wall_cp_phase_$p.csv")" -eq 65 ] || fail "wall_cp_phase_$p.csv rows"
done
if command -v gnuplot >/dev/null; then
  for p in cl_alpha.png cm_alpha.png history.png; do
    head -c 8 "$work/a/$p" | od -An -c | grep -q "P   N   G" || fail "$p is not a PNG"
  done
fi
ls "$work/a" | grep -q tmp && fail "temporary file left"
h="$work/a/forced_history.csv"
[ "$(head -1 "$h")" = "t,omega_t_over_2pi,alpha_deg,h_over_b,beta_deg,cl,cd,cm,ch,inner,inner_orders,at_cap,halved,entropy_redone" ] || fail "history header"
# explicit: no inner iterations, none at the cap
awk -F, 'NR>1 && ($10!=0 || $12!=0 || $13!=0 || $14!=0) {bad=1} END{exit bad}' "$h" || fail "convergence columns of an explicit run"
[ "$(wc -l < "$h")" -eq 201 ] || fail "history rows: $(wc -l < "$h"), want 200 + header"
# the motion: alpha = 5 sin(omega t), t = period * row / 100, period = 2 pi / (2 k M)
awk -F, 'NR==26 {exit !($2>0.2499 && $2<0.2501 && $3>4.9999 && $3<5.0001)}' "$h" || fail "alpha at a quarter period"
awk -F, 'NR==201 {exit !($1>0.785397 && $1<0.785399 && $2>1.9999 && $2<2.0001)}' "$h" || fail "time at the end"
awk -F, 'NR>1 && ($4!=0 || $5!=0) {bad=1} END{exit bad}' "$h" || fail "plunge or flap in a pitch run"
# lift follows the pitch: Cl changes sign over a cycle
awk -F, 'NR>101 && $6>mx {mx=$6} NR>101 && $6<mn {mn=$6} END{exit !(mx>0.05 && mn<-0.05)}' "$h" || fail "Cl range"
grep -q "^  cycle     Cl mean" "$work/a.txt" || fail "no cycle table"
[ "$(grep -c '^      [12] ' "$work/a.txt")" -eq 2 ] || fail "cycle rows"
awk '/^      2 /{exit !($3>0.05 && $11 ~ /%$/)}' "$work/a.txt" || fail "cycle 2 amplitude or dAmp"
grep -q "start          steady flow" "$work/a.txt" || fail "steady start"

# flap (the Fig. 6 case), time step from the CFL number, start from the freestream
rc=0
"$exe" forced "$src/cases/naca64a006_flap_fig6.ini" $small $expl --set motion.k=8 --set motion.cycles=1 \
   --set motion.start=freestream --set motion.snapshots=0,180,360 --set output.vtu=no --no-png \
   --output "$work/b" > "$work/b.txt" 2> "$work/b.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/b.err"; fail "flap run exit status $rc"; }
grep -v "gnuplot not found" "$work/b.err" | grep -q . && { cat "$work/b.err"; fail "output on stderr"; }
n=$(sed -n 's/.*time step .*(\([0-9]*\) per cycle.*/\1/p' "$work/b.txt")
[ -n "$n" ] && [ "$n" -gt 10 ] || fail "steps per cycle from the CFL number: '$n'"
[ "$(wc -l < "$work/b/forced_history.csv")" -eq $((n + 1)) ] || fail "flap history rows"
awk -F, 'NR>1 && ($3!=0) {bad=1} NR>1 && ($5>1.0000001 || $5<-1.0000001) {bad=1} END{exit bad}' \
   "$work/b/forced_history.csv" || fail "flap motion columns"
awk -F, 'NR>1 && ($9>0.0005 || $9<-0.0005) {ch=1} END{exit !ch}' "$work/b/forced_history.csv" || fail "no hinge moment"
for p in 0 180 360; do [ -s "$work/b/wall_cp_phase_$p.csv" ] || fail "no wall_cp_phase_$p.csv"; done
[ -e "$work/b/flow_phase_0.vtu" ] && fail "VTU written with output.vtu = no"
grep -q "relative to beta(t)" "$work/b.txt" || fail "phase reference"
grep -q "start          uniform freestream" "$work/b.txt" || fail "freestream start"

# a mean angle and a plunge with a phase: the grid is moved to the starting position
"$exe" forced $small $expl --set motion.k=8 --set motion.cycles=1 --set motion.alpha0=2 --set motion.h1=0.2 \
   --set motion.phase_h=90 --set motion.snapshots= --no-png --quiet --output "$work/c"
awk -F, 'NR==2 {exit !($3>1.9999 && $3<2.0001 && $4>0.199 && $4<0.2001)}' "$work/c/forced_history.csv" || fail "alpha0, h1"
ls "$work/c" | grep -q phase && fail "snapshots written with snapshots ="

# dual time stepping (the default scheme) on the Fig. 6 flap case: 32 steps of one cycle
"$exe" forced "$src/cases/naca64a006_flap_fig6.ini" $small --set motion.cycles=1 --set motion.steps_per_cycle=32 \
   --set motion.snapshots= --set output.vtu=no --no-png --output "$work/d" > "$work/d.txt" 2> "$work/d.err"
[ "$(wc -l < "$work/d/forced_history.csv")" -eq 33 ] || fail "dual history rows"
grep -q "scheme         dual time (BDF2, Newton-Krylov)" "$work/d.txt" || fail "dual scheme line"
# the steps that ended at the inner-iteration cap: counted in the summary, warned when any
n=$(sed -n 's/.*; \([0-9]*\) of [0-9]* steps stopped at the cap unconverged$/\1/p' "$work/d.txt")
[ -n "$n" ] || fail "no count of unconverged steps in the summary"
if [ "$n" -gt 0 ]; then grep -q "$n of .* stopped at the inner-iteration cap" "$work/d.err" || fail "no warning of the $n unconverged steps"
else grep -q "inner-iteration cap" "$work/d.err" && fail "a warning with no unconverged step"; fi
awk -F, 'NR>1 && ($6>0.2 || $6<-0.2) {bad=1} END{exit bad}' "$work/d/forced_history.csv" || fail "dual Cl out of bounds"
# each step's convergence: its inner iterations, and the steps at the cap are the summary's count
awk -F, 'NR>1 && ($10<1 || ($12!=0 && $12!=1) || $13<0 || $14<0) {bad=1} END{exit bad}' "$work/d/forced_history.csv" \
   || fail "dual convergence columns"
[ "$(awk -F, 'NR>1 {s+=$12} END{print s+0}' "$work/d/forced_history.csv")" -eq "$n" ] || fail "at_cap column against the summary's $n"

# explicit steps far above the stability limit: refused, naming the key
rc=0; "$exe" forced "$src/cases/naca0012_pitch_fig5.ini" $small $expl --set motion.steps_per_cycle=16 --no-png \
   --output "$work/x" 2> "$work/x.err" || rc=$?
[ $rc -eq 1 ] || fail "explicit period/16: exit status $rc"
grep -q "command line: \[motion\] steps_per_cycle = 16: the time step period/16 = .* exceeds the explicit stability limit" "$work/x.err" \
  || { cat "$work/x.err"; fail "explicit period/16 message"; }
# bad input
printf '[flow]\nmach = 6\n' > "$work/bad.ini"
rc=0; "$exe" forced "$work/bad.ini" --output "$work/bad" 2> "$work/bad.err" || rc=$?
[ $rc -eq 1 ] || fail "M = 6: exit status $rc"
grep -q "bad.ini:2: \[flow\] mach = 6: out of range" "$work/bad.err" || { cat "$work/bad.err"; fail "M = 6 message"; }
printf '[motion]\ncycles = 1\nsnapshots = 0, 400\n' > "$work/bad2.ini"
rc=0; "$exe" forced "$work/bad2.ini" --output "$work/bad" 2> "$work/bad2.err" || rc=$?
[ $rc -eq 1 ] || fail "snapshots: exit status $rc"
grep -q "bad2.ini:3: \[motion\] snapshots = 0, 400: " "$work/bad2.err" || { cat "$work/bad2.err"; fail "snapshots message"; }
rc=0; "$exe" forced $small --set deform.submesh_radius=0.1 --output "$work/bad" 2> "$work/bad3.err" || rc=$?
[ $rc -eq 1 ] || fail "small sub-mesh: exit status $rc"
grep -q "command line: \[deform\] submesh_radius = 0.1: refused: deformer:" "$work/bad3.err" || { cat "$work/bad3.err"; fail "deformer refusal"; }
rc=0; "$exe" forced --set mesh.n_surface=12 --output "$work/bad" 2> "$work/bad4.err" || rc=$?
[ $rc -eq 1 ] || fail "n_surface = 12: exit status $rc"
grep -q "command line: \[mesh\] n_surface = 12: out of range" "$work/bad4.err" || { cat "$work/bad4.err"; fail "range message"; }
echo "aeroserv forced tests passed"
