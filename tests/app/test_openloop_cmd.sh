#!/bin/sh
# aeroserv openloop: short coarse runs (2 and 3 DOF), the history, classification and
# summary, snapshots, checkpoint and restart, bad input.
set -eu
exe=$1 work=$2 src=$3 shared=$4
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
# a history CSV without its per-step convergence columns (inner..., at_cap..., halved..., entropy_redone...),
# which a restart does not restore
strip_conv() {
  awk -F, 'NR==1 {for (i = 1; i <= NF; i++) keep[i] = ($i !~ /^(inner|inner_orders|at_cap|halved|entropy_redone)(_open)?$/)}
           {o = ""; for (i = 1; i <= NF; i++) if (keep[i]) o = o (o == "" ? "" : ",") $i; print o}' "$1"
}
small="--set mesh.n_surface=64 --set mesh.n_layers=16 --set mesh.first_height=0.05 --set steady.orders=5"
fast="--set openloop.steps_per_period=32 --set openloop.dual_max_inner=20"

# the Fig. 7 section (2 DOF, mu = 10, dh/dt(0) = -0.02 c omega_alpha), 2 pitch periods
rc=0
"$exe" openloop "$src/cases/fig07_naca64a006_2dof.ini" $small $fast --set openloop.periods=2 \
   --output "$work/a" > "$work/a.txt" 2> "$work/a.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/a.err"; fail "2-DOF run exit status $rc"; }
grep -v -e "gnuplot not found" -e "stopped at the inner-iteration cap" "$work/a.err" | grep -q . && { cat "$work/a.err"; fail "output on stderr (progress off a terminal?)"; }
# the steps that ended at the inner-iteration cap: counted in the summary, warned when any
n=$(sed -n 's/.*; \([0-9]*\) of [0-9]* steps stopped at the cap unconverged$/\1/p' "$work/a.txt")
[ -n "$n" ] || fail "no count of unconverged steps in the summary"
if [ "$n" -gt 0 ]; then grep -q "$n of .* stopped at the inner-iteration cap" "$work/a.err" || fail "no warning of the $n unconverged steps"
else grep -q "inner-iteration cap" "$work/a.err" && fail "a warning with no unconverged step"; fi
for f in openloop_history.csv summary.txt steady_history.csv; do [ -s "$work/a/$f" ] || fail "no $f"; done
if command -v gnuplot >/dev/null; then
  head -c 8 "$work/a/history.png" | od -An -c | grep -q "P   N   G" || fail "history.png is not a PNG"
fi
ls "$work/a" | grep -q tmp && fail "temporary file left"
h="$work/a/openloop_history.csv"
[ "$(head -1 "$h")" = "t,omega_alpha_t_over_2pi,h_over_b,alpha_deg,beta_deg,cl,cm,ch,inner,inner_orders,at_cap,halved,entropy_redone" ] || fail "history header"
# each step's convergence: none at step 0; the steps at the cap are the summary's count
awk -F, 'NR==2 {exit !($9=="" && $11=="" && $13=="")}' "$h" || fail "convergence columns of step 0 not empty"
awk -F, 'NR>2 && ($9<1 || ($11!=0 && $11!=1) || $12<0 || $13<0) {bad=1} END{exit bad}' "$h" || fail "convergence columns"
[ "$(awk -F, 'NR>2 {s+=$11} END{print s+0}' "$h")" -eq "$n" ] || fail "at_cap column against the summary's $n"
[ "$(wc -l < "$h")" -eq 66 ] || fail "history rows: $(wc -l < "$h"), want 65 (steps 0..64) + header"
# omega_alpha = 2 M / U = 1.6/1.9: t at the end = 2 periods = 4 pi / omega_alpha = 14.92257
awk -F, 'NR==66 {exit !($2>1.9999 && $2<2.0001 && $1>14.9225 && $1<14.9227)}' "$h" || fail "time at the end"
# starts at rest at q = 0 and moves up first (dh/dt < 0 with h positive down)
awk -F, 'NR==2 {exit !($3==0 && $4==0)} NR==3 {exit !($3<0)}' "$h" || fail "initial state / first step"
awk -F, 'NR>1 && $5!=0 {bad=1} END{exit bad}' "$h" || fail "flap moved in a 2-DOF run"
awk -F, 'NR>1 && ($4>0.1 || $4<-0.1) {moved=1} END{exit !moved}' "$h" || fail "no pitch response"
grep -Eq "^  response       (decaying|flutter \(growing\)|limit cycle|divergence|neutral|unknown)" "$work/a.txt" \
   || fail "no classification line"
grep -q "omega/omega_alpha" "$work/a/summary.txt" || fail "no frequency in summary.txt"
grep -q "^  section        2 DOF: a -0.2, x_alpha 0.2, r_alpha^2 0.29" "$work/a.txt" || fail "section line"
grep -q "^  axes           elastic axis x/c = 0.4, hinge x/c = 0.75" "$work/a.txt" || fail "axes line"

# 3 DOF (the default section) from an initial pitch, VTU snapshots, checkpoints
rc=0
"$exe" openloop $small $fast --set openloop.periods=1 --set openloop.hdot0=0 --set openloop.alpha0=1 \
   --set openloop.snapshots=0,0.5 --set openloop.checkpoint_every=10 --no-png --quiet \
   --output "$work/b" 2> "$work/b.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/b.err"; fail "3-DOF run exit status $rc"; }
[ -s "$work/b/flow_period_0.vtu" ] && [ -s "$work/b/flow_period_0.5.vtu" ] || fail "snapshots"
[ -s "$work/b/openloop.checkpoint" ] || fail "no checkpoint"
awk -F, 'NR==2 {exit !($4>0.9999 && $4<1.0001)}' "$work/b/openloop_history.csv" || fail "alpha0"
awk -F, 'NR>2 && ($5>0.001 || $5<-0.001) {moved=1} END{exit !moved}' "$work/b/openloop_history.csv" \
   || fail "the elastic flap does not move"
# a checkpoint every 10 steps and at the end (step 32): continued to 1.5 periods, the
# history is that of a 1.5-period run, bit for bit
"$exe" openloop $small $fast --set openloop.periods=1.5 --set openloop.hdot0=0 --set openloop.alpha0=1 \
   --no-png --quiet --output "$work/e"
"$exe" openloop $small $fast --set openloop.periods=1.5 --set openloop.hdot0=0 --set openloop.alpha0=1 \
   --set openloop.restart="$work/b/openloop.checkpoint" --no-png --output "$work/c" > "$work/c.txt"
grep -q "restarted from .* at step 32" "$work/c.txt" || fail "restart line"
[ "$(wc -l < "$work/c/openloop_history.csv")" -eq 50 ] || fail "restarted history rows"
strip_conv "$work/e/openloop_history.csv" > "$work/e_hist.csv"
strip_conv "$work/c/openloop_history.csv" | cmp -s - "$work/e_hist.csv" || fail "restarted history differs"
# after the restart (step 32, row 34) each step's convergence as in the uninterrupted run; empty before
paste -d, "$work/e/openloop_history.csv" "$work/c/openloop_history.csv" | awk -F, \
  'NR>34 {for (i = 9; i <= 13; i++) if ($i != $(i + 13)) bad=1} NR>1 && NR<=34 && $22 != "" {bad=1} END {exit bad}' \
  || fail "restarted run's convergence columns"
# killed with SIGKILL mid-way and restarted from the last checkpoint: the final history is
# byte-for-byte that of the uninterrupted run (the 1.5-period run e above)
"$exe" openloop $small $fast --set openloop.periods=1.5 --set openloop.hdot0=0 --set openloop.alpha0=1 \
   --set openloop.checkpoint_every=2 --no-png --quiet --output "$work/k" &
pid=$!
n=0
while [ ! -s "$work/k/openloop.checkpoint" ] && [ $n -lt 3000 ]; do sleep 0.01; n=$((n + 1)); done
kill -9 $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
[ -s "$work/k/openloop.checkpoint" ] || fail "no checkpoint before the kill"
"$exe" openloop $small $fast --set openloop.periods=1.5 --set openloop.hdot0=0 --set openloop.alpha0=1 \
   --set openloop.checkpoint_every=2 --set openloop.restart="$work/k/openloop.checkpoint" --no-png \
   --output "$work/k2" > "$work/k2.txt"
step=$(sed -n 's/.*restarted from .* at step \([0-9]*\).*/\1/p' "$work/k2.txt")
echo "killed, restarted at step $step of 48"
[ -n "$step" ] && [ "$step" -lt 48 ] || fail "the run was not killed mid-way (restart at step '$step')"
strip_conv "$work/k2/openloop_history.csv" | cmp -s - "$work/e_hist.csv" || fail "history after SIGKILL and restart differs"
# a corrupted checkpoint is refused with a clear message
cp "$work/k/openloop.checkpoint" "$work/bad.checkpoint"
printf 'X' | dd of="$work/bad.checkpoint" bs=1 seek=300 conv=notrunc 2>/dev/null
rc=0; "$exe" openloop $small $fast --set openloop.periods=1.5 --set openloop.hdot0=0 --set openloop.alpha0=1 \
   --set openloop.restart="$work/bad.checkpoint" --no-png --output "$work/k3" 2> "$work/k3.err" || rc=$?
[ $rc -eq 1 ] && grep -q "checksum" "$work/k3.err" || { cat "$work/k3.err"; fail "corrupted checkpoint accepted"; }
rc=0; "$exe" openloop $small --set openloop.periods=2 --set openloop.steps_per_period=30 \
   --set openloop.restart="$work/b/openloop.checkpoint" --no-png --output "$work/d" 2> "$work/d.err" || rc=$?
[ $rc -eq 1 ] && grep -q "restart: .*written by another run" "$work/d.err" || { cat "$work/d.err"; fail "restart of another run"; }

# bad input
printf '[structure]\nn_dof = 2\nmu = 0\n' > "$work/bad.ini"
rc=0; "$exe" openloop "$work/bad.ini" --output "$work/bad" 2> "$work/bad.err" || rc=$?
[ $rc -eq 1 ] || fail "mu = 0: exit status $rc"
grep -q "bad.ini:3: \[structure\] mu = 0: out of range" "$work/bad.err" || { cat "$work/bad.err"; fail "mu = 0 message"; }
printf '[structure]\nn_dof = 2\nx_alpha = 0.6\nr_alpha2 = 0.25\n' > "$work/bad2.ini"
rc=0; "$exe" openloop "$work/bad2.ini" --output "$work/bad" 2> "$work/bad2.err" || rc=$?
[ $rc -eq 1 ] || fail "r_alpha2 <= x_alpha^2: exit status $rc"
grep -q "bad2.ini:4: \[structure\] r_alpha2 = 0.25: refused: structure: mass matrix not positive definite" \
   "$work/bad2.err" || { cat "$work/bad2.err"; fail "mass matrix message"; }
rc=0; "$exe" openloop --set structure.n_dof=2 --set openloop.beta0=1 --output "$work/bad" 2> "$work/bad3.err" || rc=$?
[ $rc -eq 1 ] && grep -q "command line: \[openloop\] beta0 = 1: an initial flap angle needs" "$work/bad3.err" \
   || { cat "$work/bad3.err"; fail "beta0 with 2 DOF"; }
rc=0; "$exe" openloop --set openloop.snapshots=1,x --output "$work/bad" 2> "$work/bad4.err" || rc=$?
[ $rc -eq 1 ] && grep -q "\[openloop\] snapshots = 1,x: expected" "$work/bad4.err" || { cat "$work/bad4.err"; fail "snapshots"; }
[ -e "$work/bad" ] && fail "output directory created for bad input"
echo "aeroserv openloop tests passed"
