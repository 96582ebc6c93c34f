#!/bin/sh
# Run the validation cases (long: tens of minutes on one core) and redraw the plots of
# docs/validation.md. Usage: validation/run.sh [BUILD_DIR] (default build-release)
set -eu
cd "$(dirname "$0")"
build=${1:-../build-release}
shared=${AEROSERV_SHARED_DATA:-../../shared/data}
if [ ! -x "$build/validation/steady_naca0012" ]; then
  cmake -S .. -B "$build" -DCMAKE_BUILD_TYPE=Release -DAEROSERV_BUILD_TESTS=OFF >/dev/null
  cmake --build "$build" -j "$(nproc)"
fi
mkdir -p results ../docs/img
echo "== steady NACA 0012: grid, far-field and trailing-edge studies"
"$build/validation/steady_naca0012" "$shared" results 3 | tee results/steady_naca0012.txt
./steady_tables.sh results
gnuplot -e "dir='results'; out='../docs/img/steady_naca0012.png'" plot_steady.gp
echo "plots in docs/img/"
