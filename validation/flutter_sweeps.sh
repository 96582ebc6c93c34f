#!/bin/sh
# The time-domain flutter boundaries of docs/validation.md §6.4 and §6.6: the paper's
# Fig. 10 section with the flap free and locked (M 0.70 to 0.90) and Isogai's case A.
# Long (hours on one core; resumable: rerun to continue). Under MPI, set
# AEROSERV_MPIRUN="mpirun -np 4" to spread the Mach numbers over ranks.
# Usage: validation/flutter_sweeps.sh [BUILD_DIR] (default build-release)
set -eu
cd "$(dirname "$0")"
build=${1:-../build-release}
if [ ! -x "$build/aeroserv" ]; then
  cmake -S .. -B "$build" -DCMAKE_BUILD_TYPE=Release -DAEROSERV_BUILD_TESTS=OFF >/dev/null
  cmake --build "$build" -j "$(nproc)"
fi
run=${AEROSERV_MPIRUN:-}
machs=0.70,0.72,0.74,0.76,0.78,0.80,0.82,0.84,0.85,0.86,0.87,0.88,0.89,0.90
common="--set flutter.machs=$machs --set flutter.u_low=1.5 --set flutter.u_high=4.5 --set flutter.periods=8 --set flutter.tolerance=0.01"
mkdir -p results/fig10_halved
# results/fig10_halved: the Fig. 10 sweeps with a capped step redone as two halves (the
# default dual_halvings = 3 since d6c16ff; docs/validation.md 6.4; Isogai into
# results/isogai_halved, not yet run with it); results/isogai_nk and
# results/fig10_nk: the converged inner iterations of 0.3 before it (Newton-Krylov to 4
# orders from the extrapolated start; docs/validation.md 6.4, 6.6). A rerun with this build
# reuses every run whose signature matches (the case keys, dual_halvings among them).
# Kept for comparison: results/fig10_nk, results/fig10_modal and results/isogai (the same
# searches with LU-SGS to 2 orders, most steps at the inner cap) and results/fig10 (0.2:
# the pitch history alone decided).
echo "== Fig. 10, flap free (3 DOF)"
$run "$build/aeroserv" flutter ../cases/fig10_naca64a006_3dof_flutter.ini $common --output results/fig10_halved/free || true
echo "== Fig. 10, flap locked (2 DOF)"
$run "$build/aeroserv" flutter ../cases/fig10_naca64a006_locked.ini $common --output results/fig10_halved/locked || true
echo "== Isogai case A"
$run "$build/aeroserv" flutter ../cases/isogai_case_a.ini --set flutter.periods=8 --set flutter.u_high=10 \
  --output results/isogai_halved || true
gnuplot -e "dir='results'; out='../docs/img/fig10_boundary.png'" plot_fig10.gp
# the incompressible (Theodorsen) flutter speed index of the same section, for the plot
"$build/aeroserv" linflutter ../cases/isogai_case_a.ini --quiet --no-png --output results/isogai/linflutter
lin=$(awk '/p-k method/ { for (i = 1; i <= NF; i++) if ($i == "U_f/sqrt(mu)") { v = $(i + 2); sub(/,$/, "", v); print v } }' \
  results/isogai/linflutter/linflutter.txt)
echo "Isogai case A, Theodorsen (incompressible): U_f/sqrt(mu) = $lin"
gnuplot -e "dir='results'; out='../docs/img/isogai_case_a.png'; lin=$lin" plot_isogai.gp
echo "plots in docs/img/fig10_boundary.png, docs/img/isogai_case_a.png"
