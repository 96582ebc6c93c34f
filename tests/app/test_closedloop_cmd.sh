#!/bin/sh
# aeroserv closedloop: a short run on a coarse mesh writes its files, the same case and
# seed give byte-identical CSV, the schedule is in the samples file, a run stopped early
# or killed and restarted from its checkpoints gives byte-identical CSV, bad input and
# bad checkpoints are refused with clear messages; and the closed_loop example runs.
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
small="--set mesh.n_surface=48 --set mesh.n_layers=12 --set mesh.first_height=0.02 --set steady.orders=5"
# 80 samples of 4 dual-time steps: 24 learning, engagement, disturbance at 72
short="--set control.samples=80 --set control.steps_per_sample=4"
case="$src/cases/fig13_beta2.ini"

rc=0
"$exe" closedloop "$case" $small $short --output "$work/a" > "$work/a.txt" 2> "$work/a.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/a.err"; fail "run exit status $rc"; }
grep -v -e "gnuplot not found" -e "stopped at the inner-iteration cap" "$work/a.err" | grep -q . && { cat "$work/a.err"; fail "output on stderr (progress off a terminal?)"; }
# the steps that ended at the inner-iteration cap: counted in the summary, warned when any
n=$(sed -n 's/.*; \([0-9]*\) of [0-9]* steps stopped at the cap unconverged$/\1/p' "$work/a.txt")
[ -n "$n" ] || fail "no count of unconverged steps in the summary"
if [ "$n" -gt 0 ]; then grep -q "$n of .* stopped at the inner-iteration cap" "$work/a.err" || fail "no warning of the $n unconverged steps"
else grep -q "inner-iteration cap" "$work/a.err" && fail "a warning with no unconverged step"; fi
for f in closedloop_samples.csv closedloop_steps.csv summary.txt; do [ -s "$work/a/$f" ] || fail "no $f"; done
if command -v gnuplot >/dev/null; then
  head -c 8 "$work/a/comparison.png" | od -An -c | grep -q "P   N   G" || fail "comparison.png is not a PNG"
fi
ls "$work/a" | grep -q tmp && fail "temporary file left"
s="$work/a/closedloop_samples.csv" w="$work/a/closedloop_steps.csv"
head -1 "$s" | grep -q "^k,step,t,omega_t_over_2pi,phase,y,y_filtered,command_deg,beta_deg,h_over_b,alpha_deg,prediction_error,gain_norm,saturated,disturbed,a_1,a_2,a_3,a_4,b_1,b_2,b_3,b_4,y_filtered_open,h_over_b_open,alpha_deg_open,beta_actuator_deg$" \
  || fail "samples header: $(head -1 "$s")"
[ "$(wc -l < "$s")" -eq 81 ] || fail "sample rows: $(wc -l < "$s")"
[ "$(wc -l < "$w")" -eq 322 ] || fail "step rows: $(wc -l < "$w"), want 320 + step 0 + header"
# schedule: learning 0..23 within 0.8 deg, engaged from 24, the disturbance at 72 only
awk -F, 'NR>1 && NR<=25 && ($5!="learning" || $8>0.8 || $8<-0.8) {bad=1} END{exit bad}' "$s" || fail "learning samples"
awk -F, 'NR==26 && $5!="engaged" {bad=1} END{exit bad}' "$s" || fail "engagement at sample 24"
awk -F, 'NR>1 && (($15==1) != ($1==72)) {bad=1} END{exit bad}' "$s" || fail "disturbance flag"
awk -F, 'NR>1 && ($9>2.0000001 || $9<-2.0000001 || $8>2.0000001 || $8<-2.0000001) {bad=1} END{exit bad}' "$s" || fail "beta_max = 2 deg"
# the open loop: at rest until the disturbance, then moving
awk -F, 'NR>1 && $1<=72 && ($26>1e-6 || $26<-1e-6) {bad=1} END{exit bad}' "$s" || fail "open loop not at rest before the disturbance"
awk -F, 'NR>1 && $1>74 && ($25>1e-4 || $25<-1e-4) {moved=1} END{exit !moved}' "$s" || fail "open loop not disturbed"
for k in "sampling       T_e" "verdict" "pitch amplitude" "engaged at sample 24" "at most 1.874 deg per T_e"; do
  grep -q "$k" "$work/a.txt" || fail "summary line '$k'"
done
cmp -s "$work/a.txt" "$work/a/summary.txt" || true

# the same case and seed: byte-identical CSV
"$exe" closedloop "$case" $small $short --no-png --quiet --output "$work/b"
cmp "$work/a/closedloop_samples.csv" "$work/b/closedloop_samples.csv" || fail "samples differ between identical runs"
cmp "$work/a/closedloop_steps.csv" "$work/b/closedloop_steps.csv" || fail "steps differ between identical runs"
# stopped after 40 samples with checkpoints, continued to 80: the CSV of the 80-sample run
# (both loops continued from their checkpoints)
"$exe" closedloop "$case" $small $short --set control.samples=40 --set control.checkpoint_every=16 --no-png --quiet \
  --output "$work/h"
for f in closedloop.checkpoint closedloop_open.checkpoint; do [ -s "$work/h/$f" ] || fail "no $f"; done
ls "$work/h" | grep -q tmp && fail "temporary checkpoint left"
"$exe" closedloop "$case" $small $short --set control.restart="$work/h/closedloop.checkpoint" --no-png \
  --output "$work/h2" > "$work/h2.txt"
grep -q "closed loop restarted from .* at step 160; open loop from .*closedloop_open.checkpoint at step 160" "$work/h2.txt" \
  || { cat "$work/h2.txt"; fail "restart line"; }
cmp "$work/a/closedloop_samples.csv" "$work/h2/closedloop_samples.csv" \
  || fail "closedloop_samples.csv of the continued run differs from the uninterrupted one"
strip_conv "$work/a/closedloop_steps.csv" > "$work/a_steps.csv"
strip_conv "$work/h2/closedloop_steps.csv" > "$work/h2_steps.csv"
cmp "$work/a_steps.csv" "$work/h2_steps.csv" || fail "closedloop_steps.csv of the continued run differs from the uninterrupted one"
# the convergence columns: empty up to the restart's step 160, the same as the uninterrupted run's after it
c=$(head -1 "$work/h2/closedloop_steps.csv" | tr , '\n' | grep -n '^inner$' | cut -d: -f1)
[ -n "$c" ] || fail "no inner column in closedloop_steps.csv"
awk -F, -v c="$c" 'NR>1 && NR<=162 && $c != "" {bad=1} NR>162 && $c == "" {bad=1} END {exit bad}' \
  "$work/h2/closedloop_steps.csv" || fail "convergence columns of the continued run"
paste -d, "$work/a/closedloop_steps.csv" "$work/h2/closedloop_steps.csv" | awk -F, -v c="$c" \
  'NR==1 {n = NF / 2} NR>162 {for (i = c; i <= n; i++) if ($i != $(i + n)) bad=1} END {exit bad}' \
  || fail "convergence columns after the restart differ from the uninterrupted run's"
# the closed loop's checkpoint alone: the open loop runs from the start, same CSV
mkdir -p "$work/h3"; cp "$work/h/closedloop.checkpoint" "$work/h3/"
"$exe" closedloop "$case" $small $short --set control.restart="$work/h3/closedloop.checkpoint" --no-png \
  --output "$work/h4" > "$work/h4.txt"
grep -q "closed loop restarted from .* at step 160; open loop from the start" "$work/h4.txt" || fail "restart line (open loop from the start)"
cmp "$work/a/closedloop_samples.csv" "$work/h4/closedloop_samples.csv" || fail "closedloop_samples.csv after a closed-loop-only restart differs"
strip_conv "$work/h4/closedloop_steps.csv" | cmp - "$work/a_steps.csv" || fail "closedloop_steps.csv after a closed-loop-only restart differs"
# killed with SIGKILL during the open loop and restarted: byte-identical CSV
"$exe" closedloop "$case" $small $short --set control.checkpoint_every=4 --no-png --quiet --output "$work/k" &
pid=$!
n=0
while [ ! -s "$work/k/closedloop_open.checkpoint" ] && [ $n -lt 6000 ]; do sleep 0.01; n=$((n + 1)); done
kill -9 $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
[ -s "$work/k/closedloop_open.checkpoint" ] || fail "no open-loop checkpoint before the kill"
"$exe" closedloop "$case" $small $short --set control.checkpoint_every=4 --set control.restart="$work/k/closedloop.checkpoint" \
  --no-png --output "$work/k2" > "$work/k2.txt"
step=$(sed -n 's/.*open loop from .* at step \([0-9]*\).*/\1/p' "$work/k2.txt")
echo "killed, open loop restarted at step $step of 320"
[ -n "$step" ] && [ "$step" -lt 320 ] || fail "the run was not killed mid-way (open loop restarted at step '$step')"
cmp "$work/a/closedloop_samples.csv" "$work/k2/closedloop_samples.csv" || fail "closedloop_samples.csv after SIGKILL and restart differs"
strip_conv "$work/k2/closedloop_steps.csv" | cmp - "$work/a_steps.csv" || fail "closedloop_steps.csv after SIGKILL and restart differs"
# explicit steps far above the stability limit: refused before the run, naming the key
rc=0; "$exe" closedloop "$case" $small $short --set control.scheme=explicit --no-png --output "$work/x" 2> "$work/x.err" || rc=$?
[ $rc -eq 1 ] || fail "explicit T_e/4: exit status $rc"
grep -q "command line: \[control\] steps_per_sample = 4: the time step T_e/4 = .* exceeds the explicit stability limit .*use steps_per_sample = 0 (automatic) or at least" "$work/x.err" \
  || { cat "$work/x.err"; fail "explicit T_e/4 message"; }
[ -e "$work/x/closedloop_samples.csv" ] && fail "explicit T_e/4: samples written"
# a damaged checkpoint, one of another configuration, one of a longer run: refused
cp "$work/h/closedloop.checkpoint" "$work/bad.checkpoint"
printf 'X' | dd of="$work/bad.checkpoint" bs=1 seek=300 conv=notrunc 2>/dev/null
rc=0; "$exe" closedloop "$case" $small $short --set control.restart="$work/bad.checkpoint" --no-png --quiet \
  --output "$work/r1" 2> "$work/r1.err" || rc=$?
[ $rc -eq 1 ] && grep -q "restart: adaptive: .*bad.checkpoint: checksum mismatch" "$work/r1.err" \
  || { cat "$work/r1.err"; fail "damaged checkpoint accepted"; }
rc=0; "$exe" closedloop "$case" $small $short --set control.r_u=0.02 --set control.restart="$work/h/closedloop.checkpoint" \
  --no-png --quiet --output "$work/r2" 2> "$work/r2.err" || rc=$?
[ $rc -eq 1 ] && grep -q "written by a loop of another configuration: r_u = 0.01 there, 0.02 in this loop" "$work/r2.err" \
  || { cat "$work/r2.err"; fail "checkpoint of another configuration accepted"; }
rc=0; "$exe" closedloop "$case" $small $short --set control.samples=20 --set control.restart="$work/h/closedloop.checkpoint" \
  --no-png --quiet --output "$work/r3" 2> "$work/r3.err" || rc=$?
[ $rc -eq 1 ] && grep -q "holds 40 samples.*a longer run than \[control\] samples" "$work/r3.err" \
  || { cat "$work/r3.err"; fail "checkpoint of a longer run accepted"; }
rc=0; "$exe" closedloop "$case" $small $short --set control.restart="$work/nothing.checkpoint" --no-png --quiet \
  --output "$work/r4" 2> "$work/r4.err" || rc=$?
[ $rc -eq 1 ] && grep -q "nothing.checkpoint: cannot open" "$work/r4.err" || { cat "$work/r4.err"; fail "missing checkpoint"; }

# another seed: another excitation
"$exe" closedloop "$case" $small --set control.samples=4 --set control.steps_per_sample=2 --set control.seed=7 \
  --set control.compare_open_loop=false --no-png --quiet --output "$work/c"
[ "$(sed -n 3p "$work/c/closedloop_samples.csv" | cut -d, -f8)" != "$(sed -n 3p "$work/a/closedloop_samples.csv" | cut -d, -f8)" ] \
  || fail "seed has no effect"
head -1 "$work/c/closedloop_samples.csv" | grep -q open && fail "open-loop columns without compare_open_loop"

# eta is reported as without effect (2-DOF section, kinematic flap)
"$exe" closedloop "$src/cases/fig17_eta075.ini" $small --set control.samples=2 --set control.steps_per_sample=2 \
  --set control.compare_open_loop=false --no-png --output "$work/d" > "$work/d.txt"
grep -q "eta            0.75: no effect on the motion" "$work/d.txt" || fail "eta note"
"$exe" closedloop "$case" $small --set control.samples=2 --set control.steps_per_sample=2 \
  --set control.compare_open_loop=false --no-png --quiet --output "$work/e"
# the motion and the sensor (columns 1-9) are the same; the actuator torque and power scale with eta
cut -d, -f1-9 "$work/d/closedloop_steps.csv" > "$work/d.motion"
cut -d, -f1-9 "$work/e/closedloop_steps.csv" > "$work/e.motion"
cmp "$work/d.motion" "$work/e.motion" || fail "eta 0.75 changed the run"
awk -F, 'NR == FNR { if (FNR > 1) t[FNR] = $12; next }
         FNR > 1 && $12 != 0 { r = t[FNR] / $12; if (r < 0.7499999 || r > 0.7500001) bad = 1 } END { exit bad }' \
  "$work/d/closedloop_steps.csv" "$work/e/closedloop_steps.csv" || fail "the torque does not scale with eta"

# bad input: file:line: [control] key = value
printf '[control]\nsamples = 4\nr_u = 0\n' > "$work/bad1.ini"
rc=0; "$exe" closedloop "$work/bad1.ini" --output "$work/bad" 2> "$work/bad1.err" || rc=$?
[ $rc -eq 1 ] || fail "r_u = 0: exit status $rc"
grep -q "bad1.ini:3: \[control\] r_u = 0: out of range" "$work/bad1.err" || { cat "$work/bad1.err"; fail "r_u = 0 message"; }
printf '[control]\nbeta_max = 0\n' > "$work/bad2.ini"
rc=0; "$exe" closedloop "$work/bad2.ini" --output "$work/bad" 2> "$work/bad2.err" || rc=$?
[ $rc -eq 1 ] || fail "beta_max = 0: exit status $rc"
grep -q "bad2.ini:2: \[control\] beta_max = 0: out of range" "$work/bad2.err" || { cat "$work/bad2.err"; fail "beta_max = 0 message"; }
# a value only the library can judge: the learning amplitude above beta_max
printf '[control]\nsamples = 2\nsteps_per_sample = 2\nbeta_max = 0.5\n' > "$work/bad3.ini"
rc=0; "$exe" closedloop "$work/bad3.ini" $small --output "$work/bad" 2> "$work/bad3.err" || rc=$?
[ $rc -eq 1 ] || fail "learning amplitude: exit status $rc"
grep -q "default: \[control\] learning_amplitude = 0.8: refused: adaptive: random_amplitude = " "$work/bad3.err" \
  || { cat "$work/bad3.err"; fail "learning amplitude message"; }
printf '[control]\nmodes = 0\n' > "$work/bad5.ini"
rc=0; "$exe" closedloop "$work/bad5.ini" --output "$work/bad" 2> "$work/bad5.err" || rc=$?
[ $rc -eq 1 ] || fail "modes = 0: exit status $rc"
grep -q "bad5.ini:2: \[control\] modes = 0: out of range \[1, 16\]" "$work/bad5.err" || { cat "$work/bad5.err"; fail "modes = 0 message"; }
printf '[control]\nt_e = 0\n' > "$work/bad6.ini"
rc=0; "$exe" closedloop "$work/bad6.ini" --output "$work/bad" 2> "$work/bad6.err" || rc=$?
[ $rc -eq 1 ] || fail "t_e = 0: exit status $rc"
grep -q "bad6.ini:2: \[control\] t_e = 0: out of range" "$work/bad6.err" || { cat "$work/bad6.err"; fail "t_e = 0 message"; }
printf '[control]\nr_u = -1\n' > "$work/bad7.ini"
rc=0; "$exe" closedloop "$work/bad7.ini" --output "$work/bad" 2> "$work/bad7.err" || rc=$?
[ $rc -eq 1 ] || fail "r_u = -1: exit status $rc"
grep -q "bad7.ini:2: \[control\] r_u = -1: out of range" "$work/bad7.err" || { cat "$work/bad7.err"; fail "r_u = -1 message"; }
printf '[control]\nbeta_max = -2\n' > "$work/bad8.ini"
rc=0; "$exe" closedloop "$work/bad8.ini" --output "$work/bad" 2> "$work/bad8.err" || rc=$?
[ $rc -eq 1 ] || fail "beta_max = -2: exit status $rc"
grep -q "bad8.ini:2: \[control\] beta_max = -2: out of range" "$work/bad8.err" || { cat "$work/bad8.err"; fail "beta_max = -2 message"; }
printf '[control]\ndisturbance = wind\n' > "$work/bad4.ini"
rc=0; "$exe" closedloop "$work/bad4.ini" --output "$work/bad" 2> "$work/bad4.err" || rc=$?
[ $rc -eq 1 ] || fail "disturbance kind: exit status $rc"
grep -q "bad4.ini:2: \[control\] disturbance = wind" "$work/bad4.err" || { cat "$work/bad4.err"; fail "disturbance kind message"; }

# the example (public API only), small arguments: samples, steps per sample
ex="$(dirname "$exe")/examples/closed_loop"
if [ -x "$ex" ]; then
  "$ex" 30 2 > "$work/ex.txt" || fail "example exit status"
  grep -q "^sample  29" "$work/ex.txt" || { cat "$work/ex.txt"; fail "example output"; }
  grep -q "engaged" "$work/ex.txt" || fail "example: no engagement"
  # the library's verdict: 30 samples end before the disturbance (sample 72)
  grep -q "^pitch amplitude: .* in the last: undecided (before the disturbance)$" "$work/ex.txt" \
    || { tail -2 "$work/ex.txt"; fail "example: verdict"; }
fi
echo "aeroserv closedloop tests passed"
