#!/bin/sh
# Run the validation cases (long: tens of minutes on one core) and redraw the plots of
# docs/validation.md. Usage: validation/run.sh [BUILD_DIR] (default build-release)
set -eu
cd "$(dirname "$0")"
build=${1:-../build-release}
shared=${AEROSERV_SHARED_DATA:-../data/meshes}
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

echo "== oscillating flap, the paper's Fig. 6 (dual time, 128 steps per cycle, 3 cycles)"
"$build/aeroserv" forced ../cases/naca64a006_flap_fig6.ini --set motion.steps_per_cycle=128 --output results/fig6
./fig6_upper.sh results/fig6
gnuplot -e "dir='results/fig6'; out='../docs/img/fig6_flap_cp.png'" plot_fig6.gp
echo "== forced pitch, AGARD CT5 (dual time, 128 steps per cycle, 3 cycles)"
"$build/aeroserv" forced ../cases/naca0012_ct5.ini --set motion.steps_per_cycle=128 --output results/ct5
echo "== the servo's step response, section held (docs/validation.md 6.8; the Python package of the build)"
PYTHONPATH="$build/python" /usr/bin/python3 servo_step.py ../docs/img/servo_step.png || echo "servo_step.py needs the Python package (AEROSERV_PYTHON, python3-cffi)"
