#!/bin/sh
# The stiff-servo limit (issue 14, docs/validation.md §6.8): the Fig. 13 closed loop over the
# learning period and the first ten engaged samples (34 samples), with the kinematic actuator
# and with the servo at growing omega_s/omega_alpha: over the learning period (the same
# commands) the largest difference of the pitch from the kinematic run's and of the flap from
# the actuator's output; the largest difference of the first ten engaged commands.
# The servo flap has the [structure] inertia (r_beta2 0.0036, x_beta 0.008) unless SV_LIGHT=1
# (r_beta2 = 1e-3, x_beta = 0). About a minute per run on one core.
#
#   validation/servo_stiffness.sh [BUILD_DIR]     (default ../build-release)
#   SV_RATIOS="5 20 100 1000" SV_LIGHT=1 validation/servo_stiffness.sh
# Each row is also appended to results/servo/stiffness/table.csv (plot_servo_stiffness.gp).
set -eu
cd "$(dirname "$0")"
build=${1:-../build-release}
ratios=${SV_RATIOS:-"5 20 100 1000"}
light=${SV_LIGHT:-0}
out=results/servo/stiffness
mkdir -p "$out"
[ -x "$build/aeroserv" ] || { echo "no $build/aeroserv: build first (cmake --build $build)" >&2; exit 1; }
common="--set control.samples=34 --set control.compare_open_loop=false --quiet --no-png"
inertia=""
suffix=""
if [ "$light" = 1 ]; then inertia="--set structure.r_beta2=0.001 --set structure.x_beta=0"; suffix=_light; fi
run() { # dir sets...
  d=$1; shift
  # shellcheck disable=SC2086
  [ -s "$d/closedloop_steps.csv" ] || "$build/aeroserv" closedloop ../cases/fig13_beta2.ini $common --output "$d" "$@" \
    > "$d.log" 2>&1 || { echo "servo_stiffness: $d failed, see $d.log" >&2; exit 1; }
}
run "$out/kinematic"
[ -f "$out/table.csv" ] || echo "omega_s_ratio,light,max_dalpha_deg,alpha_peak_deg,max_dbeta_deg,commands_pct" > "$out/table.csv"
printf "%-22s %24s %16s %18s\n" "omega_s/omega_alpha" "learning: max|da| (of) deg" "max|b-b_a| deg" "commands 24-33 %"
for w in $ratios; do
  d="$out/servo_$w$suffix"
  # shellcheck disable=SC2086
  run "$d" --set control.actuator=servo --set control.servo_omega_ratio="$w" $inertia
  # the learning period ends at sample 24's step; steps: alpha_deg column 5, beta_deg 6,
  # beta_actuator_deg the last column
  last=$(awk -F, '$1 == 24 { print $2 }' "$out/kinematic/closedloop_samples.csv")
  da=$(paste -d, "$out/kinematic/closedloop_steps.csv" "$d/closedloop_steps.csv" | awk -F, -v last="$last" '
    NR == 1 { n = split($0, h, ","); half = n / 2; next }
    $1 + 0 <= last + 0 { d = $5 - $(half + 5); if (d < 0) d = -d; if (d > m) m = d
      a = $5; if (a < 0) a = -a; if (a > p) p = a
      e = $(half + 6) - $(n); if (e < 0) e = -e; if (e > mb) mb = e }
    END { printf "%.4g %.4g %.4g", m, p, mb }')
  du=$(paste -d, "$out/kinematic/closedloop_samples.csv" "$d/closedloop_samples.csv" | awk -F, '
    NR == 1 { n = split($0, h, ","); half = n / 2; next }
    $1 >= 24 && $1 < 34 { d = $8 - $(half + 8); if (d < 0) d = -d; if (d > m) m = d
      a = $8; if (a < 0) a = -a; if (a > p) p = a }
    END { printf("%.3g", (p > 0 ? 100 * m / p : 0)) }')
  set -- $da
  printf "%-22s %14s (%8s) %16s %18s\n" "$w$suffix" "$1" "$2" "$3" "$du"
  echo "$w,$light,$1,$2,$3,$du" >> "$out/table.csv"
done
