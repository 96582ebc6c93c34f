#!/bin/sh
# [output] fields_every: openloop, forced and closedloop write the flow fields as a VTU series
# with a ParaView .pvd collection, read back with VTK's Python reader (python3-vtk9): the
# snapshots in time order, the mesh's point count, the flow arrays, the grid moving.
set -eu
exe=$1 work=$2 src=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3 # Debian's, with python3-vtk9 (scripts/install-deps)
"$py" -c "import vtkmodules.vtkIOXML" || fail "VTK's Python module missing: run scripts/install-deps"
small="--set mesh.n_surface=48 --set mesh.n_layers=12 --set mesh.first_height=0.02 --set steady.orders=5"
nodes=$((48 * 12)) # the O-mesh's nodes: n_surface x n_layers
# open loop: 2 periods of 16 steps, a snapshot every 8 steps and at step 0: 5
"$exe" openloop "$src/cases/fig07_naca64a006_2dof.ini" $small --set openloop.periods=2 \
  --set openloop.steps_per_period=16 --set output.fields_every=8 --no-png --quiet --output "$work/ol" \
  > "$work/ol.txt" 2> "$work/ol.err" || { cat "$work/ol.err"; fail "openloop"; }
"$py" "$src/tests/python/read_series.py" "$work/ol/openloop_fields.pvd" $nodes 5 moving || fail "openloop series"
# a window: fields_from 8, fields_to 24, every 8: steps 8, 16, 24
"$exe" openloop "$src/cases/fig07_naca64a006_2dof.ini" $small --set openloop.periods=2 \
  --set openloop.steps_per_period=16 --set output.fields_every=8 --set output.fields_from=8 --set output.fields_to=24 \
  --no-png --quiet --output "$work/olw" > /dev/null 2> "$work/olw.err" || { cat "$work/olw.err"; fail "openloop window"; }
"$py" "$src/tests/python/read_series.py" "$work/olw/openloop_fields.pvd" $nodes 3 moving || fail "openloop window series"
# forced motion: 2 cycles of 12 steps, every 3 steps (quarter cycles: half cycles would find the
# pitch back at alpha_0 each time): 9
"$exe" forced "$src/cases/naca0012_ct5.ini" $small --set motion.cycles=2 --set motion.steps_per_cycle=12 \
  --set output.fields_every=3 --no-png --quiet --output "$work/fo" > "$work/fo.txt" 2> "$work/fo.err" \
  || { cat "$work/fo.err"; fail "forced"; }
"$py" "$src/tests/python/read_series.py" "$work/fo/forced_fields.pvd" $nodes 9 moving || fail "forced series"
# closed loop: 6 samples of 4 steps, every 8 steps: 4, the open loop's series beside it
"$exe" closedloop "$src/cases/fig13_beta2.ini" $small --set control.samples=6 --set control.steps_per_sample=4 \
  --set control.dual_max_inner=10 --set output.fields_every=8 --no-png --quiet --output "$work/cl" \
  > "$work/cl.txt" 2> "$work/cl.err" || { cat "$work/cl.err"; fail "closedloop"; }
"$py" "$src/tests/python/read_series.py" "$work/cl/closedloop_fields.pvd" $nodes 4 || fail "closedloop series"
"$py" "$src/tests/python/read_series.py" "$work/cl/closedloop_open_fields.pvd" $nodes 4 || fail "open-loop series"
# none by default
"$exe" closedloop "$src/cases/fig13_beta2.ini" $small --set control.samples=2 --set control.steps_per_sample=4 \
  --set control.dual_max_inner=10 --no-png --quiet --output "$work/none" > /dev/null 2>&1 || fail "closedloop (none)"
ls "$work/none" | grep -q "fields" && fail "a series written without fields_every"
# an unwritable series is refused with its file named, the run stops
mkdir -p "$work/ro/openloop_fields_000000.vtu" # a directory where the first snapshot goes
if "$exe" openloop "$src/cases/fig07_naca64a006_2dof.ini" $small --set openloop.periods=1 \
  --set openloop.steps_per_period=8 --set output.fields_every=4 --no-png --quiet --output "$work/ro" \
  > /dev/null 2> "$work/ro.err"; then fail "an unwritable snapshot accepted"; fi
grep -q "openloop_fields_000000.vtu" "$work/ro.err" || { cat "$work/ro.err"; fail "the unwritable file not named"; }
echo "fields series: ok"
