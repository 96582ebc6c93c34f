#!/bin/sh
# The scaling table of bench/README.md: generated O-meshes of 4 k to 1 M nodes, one
# process per size (peak memory is per process), one thread, then 1 against 2 threads
# on the 256 k-node mesh. Wants an otherwise idle machine with two free cores.
# Usage: bench/scale.sh [BUILD_DIR] (default build-release)
set -eu
cd "$(dirname "$0")"
build=${1:-../build-release}
cmake -S .. -B "$build" -DCMAKE_BUILD_TYPE=Release -DAEROSERV_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" >/dev/null
echo "== one thread: 4 k, 16 k, 64 k, 256 k, 1 M nodes"
for m in NACA0012:128:32 NACA0012:256:64 NACA0012:512:128 NACA0012:1024:256; do
  OMP_NUM_THREADS=1 "$build/bench/scale" "$m" 1
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
OMP_NUM_THREADS=1 "$build/bench/scale" NACA0012:2048:512 1 "$tmp/m1.su2"
echo "== the same 1 M-node mesh read back from SU2"
OMP_NUM_THREADS=1 "$build/bench/scale" "$tmp/m1.su2" 1
echo "== 256 k nodes, 1 and 2 threads, three times each (the figures vary by some 10 % between processes: take the median)"
for rep in 1 2 3; do
  OMP_NUM_THREADS=2 "$build/bench/scale" NACA0012:1024:256 1
  OMP_NUM_THREADS=2 "$build/bench/scale" NACA0012:1024:256 2
done
