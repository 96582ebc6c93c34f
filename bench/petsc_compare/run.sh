#!/bin/sh
# bench/petsc_compare/run.sh [BUILD_DIR] [REPS]: the Newton-Krylov solver's hand-written block
# ILU(0) + GMRES (lib/flow/newton.c) against PETSc's on the same block systems. Builds
# dump_system (against BUILD_DIR's static library, default build) and petsc_solve (pkg-config
# PETSc: outside CMake, the project takes no PETSc dependency), dumps the systems of two
# cases, solves each REPS times (default 200) with both, prints a table. One thread.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
reps=${2:-200}
out=${OUT_DIR:-$build/petsc_compare}
mkdir -p "$out"
pkg-config --exists PETSc || { echo "bench/petsc_compare: PETSc not found: apt-get install petsc-dev (a bench-only dependency)"; exit 1; }
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
cc=${CC:-cc}
opt="-O2 -std=c11 -D_POSIX_C_SOURCE=200809L -Wall -Wextra"
$cc $opt -fopenmp -I"$root/include" -I"$root/lib" "$here/dump_system.c" -o "$out/dump_system" \
    "$build/libaeroserv.a" $(pkg-config --libs openblas lapacke inih) -lm
mpicc $opt $(pkg-config --cflags PETSc) "$here/petsc_solve.c" -o "$out/petsc_solve" $(pkg-config --libs PETSc) -lm
echo "PETSc $(pkg-config --modversion PETSc), $(date -u '+%Y-%m-%d %H:%M UTC'), $reps repetitions, $(uname -m)"
cd "$root"
"$out/dump_system" "$out" "$reps" > "$out/ours.txt"
cat "$out/ours.txt"
: > "$out/petsc.txt"
for c in dual steady; do
    "$out/petsc_solve" "$out/$c.sys" "$c" "$reps" | tee -a "$out/petsc.txt"
done
# the tables: ours against PETSc's default GMRES in the given ordering, then every variant
awk '
function v(key,   i) { for (i = 1; i < NF; i++) if ($i == key) return $(i + 1); return "?" }
$1 == "case" { c = $2; nodes[c] = v("nodes"); blocks[c] = v("blocks"); cfl[c] = v("cfl")
    ours[c] = sprintf("%.2f / %.2f / %d / %.4f", v("ours_factor_ms"), v("ours_solve_ms"), v("ours_iters"), v("ours_relres"))
    oit[c] = sprintf("%.3f | %.3f | %.3f", v("ours_solve_ms") / v("ours_iters"), v("ours_ilu_apply_ms"), v("ours_matvec_ms"))
    ctx[c] = sprintf("one residual evaluation (one matrix-free product) %.2f ms; one whole aeroserv__flow_nk_iterate %.2f ms (%d matrix-free GMRES iterations)", v("eval_ms"), v("nk_iter_ms"), v("nk_krylov"))
    order[++nc] = c }
$1 == "petsc" { c = $2; k = ++np[c]; var[c, k] = $3
    pet[c, k] = sprintf("%.2f / %.2f / %d / %.4f", v("factor_ms"), v("solve_ms"), v("iters"), v("relres"))
    pit[c, k] = sprintf("%.3f | %.3f | %.3f | %.2f", v("solve_ms") / v("iters"), v("pcapply_ms"), v("matmult_ms"), v("symbolic_ms")) }
END {
    print ""
    print "| case | nodes | nonzero blocks | CFL | ours: factor ms / solve ms / its / rel. residual | PETSc (" var[order[1], 1] "): factor ms / solve ms / its / rel. residual |"
    print "|---|---|---|---|---|---|"
    for (q = 1; q <= nc; q++) { c = order[q]
        printf "| %s | %s | %s | %s | %s | %s |\n", c, nodes[c], blocks[c], cfl[c], ours[c], pet[c, 1] }
    print ""
    print "| case | solver (ordering/orthogonalisation) | factor ms / solve ms / its / rel. residual | solve ms per iteration | ILU apply ms | MatMult ms | symbolic ms |"
    print "|---|---|---|---|---|---|---|"
    for (q = 1; q <= nc; q++) { c = order[q]
        printf "| %s | ours (given/mgs) | %s | %s | |\n", c, ours[c], oit[c]
        for (k = 1; k <= np[c]; k++) printf "| %s | PETSc %s | %s | %s |\n", c, var[c, k], pet[c, k], pit[c, k] }
    print ""
    for (q = 1; q <= nc; q++) printf "%s: %s\n", order[q], ctx[order[q]]
}' "$out/ours.txt" "$out/petsc.txt"
