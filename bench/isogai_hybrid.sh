#!/bin/sh
# Dual-time inner iterations on a read hybrid mesh: Isogai's case A (cases/isogai_case_a.ini,
# M 0.85, U 4) on SU2's 6 532-node NACA 64A010 mesh (data/meshes/, triangles and
# quadrilaterals, far field at 200 chords), one pitch period of 64 steps from the steady
# flow, at three inner settings: the defaults of 0.3 (Newton-Krylov with the held switch, 4
# orders, at most 30), LU-SGS to 2 orders at most 50 iterations (the inner defaults of 0.2,
# here with the held switch and extrapolated start of 0.3), and LU-SGS to 4 orders (at most
# 1 000). Prints per setting the inner iterations per step, the steps that stopped at the cap,
# seconds per step and the pitch at the end (how far the under-converged answer is). Issue 12
# item 5.
#   bench/isogai_hybrid.sh [BUILD_DIR]     (default ../build-release, built when missing)
# Environment: OMP_NUM_THREADS (default 1), OUT (default a new temporary directory).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${1:-$root/build-release}
exe=$build/aeroserv
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
if [ ! -x "$exe" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DAEROSERV_BUILD_TESTS=OFF >/dev/null
  cmake --build "$build" -j "$(nproc)" --target aeroserv_app >/dev/null
fi
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
mesh=$root/data/meshes/mesh_NACA64A010_hybrid_inv.su2
printf "%-34s %14s %12s %10s %12s %s\n" "inner setting" "inner/step" "at the cap" "s/step" "alpha end" "(deg)"
for v in "defaults:newton:4:30" "lusgs_2:lusgs:2:50" "lusgs_4:lusgs:4:1000"; do
  IFS=: read -r tag scheme orders cap <<EOV
$v
EOV
  d=$out/$tag
  # the 0.3 defaults are the case's own (no inner setting overridden)
  if [ "$tag" = defaults ]; then inner=""; else
    inner="--set openloop.dual_scheme=$scheme --set openloop.dual_orders=$orders --set openloop.dual_max_inner=$cap"
  fi
  # shellcheck disable=SC2086
  "$exe" openloop "$root/cases/isogai_case_a.ini" --quiet --no-png --output "$d" \
    --set mesh.source=file --set mesh.file="$mesh" --set openloop.periods=1 \
    $inner --set output.vtu=false > "$d.log" 2>&1 || { cat "$d.log"; exit 1; }
  awk -v tag="$tag ($scheme, $orders orders, cap $cap)" '
    /^  scheme / { for (i = 1; i <= NF; i++) { if ($i == "inner") inner = $(i - 1); if ($i == "of" && $(i + 2) == "steps") { cap = $(i - 1) "/" $(i + 1) } } }
    /^  time step / { for (i = 1; i <= NF; i++) if ($i == "steps") steps = $(i - 1) }
    /^  wall time / { wall = $3 }
    /^  final / { for (i = 1; i <= NF; i++) if ($i == "alpha") alpha = $(i + 1) }
    END { if (cap == "") cap = "0/" steps; printf "%-34s %14s %12s %10.4f %12s\n", tag, inner, cap, wall / steps, alpha }' "$d/summary.txt"
done
echo "outputs in $out"
