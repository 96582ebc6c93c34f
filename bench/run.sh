#!/bin/sh
# Build in Release and run the benchmarks; prints the figures of bench/README.md.
# One thread (OMP_NUM_THREADS=1) unless a benchmark sets its own; bench/scale.sh and
# bench/flutter_mpi.sh (threads, large meshes, MPI) are separate: they want an idle machine.
set -eu
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
cd "$(dirname "$0")"
build=${1:-../build-release}
shared=${AEROSERV_SHARED_DATA:-../data/meshes}
cmake -S .. -B "$build" -DCMAKE_BUILD_TYPE=Release -DAEROSERV_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" >/dev/null
echo "== bench/steady on SU2's NACA 0012 mesh"
"$build/bench/steady" "$shared/mesh_NACA0012_inv.su2"
echo "== bench/steady on the default generated mesh"
"$build/bench/steady" NACA0012:128:32
echo "== bench/forced on the default generated mesh"
"$build/bench/forced" NACA0012:128:32
echo "== bench/openloop on the paper-size mesh"
"$build/bench/openloop" NACA64A006:128:32 15 0.5 64
echo "== bench/closedloop on the paper-size mesh (Fig. 13 case, 100 samples)"
OMP_NUM_THREADS=1 "$build/bench/closedloop" ../cases/fig13_beta2.ini 100
