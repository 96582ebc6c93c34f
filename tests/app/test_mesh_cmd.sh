#!/bin/sh
# aeroserv mesh: default case, a case file reading SU2's mesh, overrides, and bad input.
set -eu
exe=$1 work=$2 src=$3 shared=$4
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# default case: report, VTU, PNG pictures
"$exe" mesh --output "$work/default" > "$work/default.txt"
grep -q "nodes              4096" "$work/default.txt" || fail "default mesh size"
grep -q "wall nodes         128" "$work/default.txt" || fail "default wall nodes"
grep -q "inverted cells     0" "$work/default.txt" || fail "inverted cells"
[ -s "$work/default/mesh.vtu" ] || fail "no VTU"
if command -v gnuplot >/dev/null; then
  for p in mesh_near.png mesh_far.png; do
    head -c 8 "$work/default/$p" | od -An -c | grep -q "P   N   G" || fail "$p is not a PNG"
  done
fi

# SU2 mesh read through a case file, with an override, SU2 written back
cat > "$work/su2.ini" <<INI
[mesh]
source = file
file = $shared/mesh_NACA0012_inv.su2
[output]
su2 = yes
png = no
INI
"$exe" mesh "$work/su2.ini" --output "$work/su2" > "$work/su2.txt"
grep -q "nodes              5233" "$work/su2.txt" || fail "SU2 node count"
grep -q "cells              10216 (10216 triangles" "$work/su2.txt" || fail "SU2 cell count"
"$exe" mesh --set mesh.source=file --set "mesh.file=$work/su2/mesh.su2" --set output.png=no \
   --output "$work/su2b" > "$work/su2b.txt"
grep -q "nodes              5233" "$work/su2b.txt" || fail "written SU2 re-read"
# a mesh file where the case file goes: the built-in case on that mesh (SU2 and Gmsh)
"$exe" mesh "$shared/mesh_NACA0012_inv.su2" --no-png --output "$work/direct" > "$work/direct.txt" \
  || fail "aeroserv mesh FILE.su2"
grep -q "nodes              5233" "$work/direct.txt" || fail "aeroserv mesh FILE.su2: node count"
"$exe" mesh "$src/tests/data/naca0012_small_v41.msh" --no-png --output "$work/direct2" > "$work/direct2.txt" \
  || fail "aeroserv mesh FILE.msh"
grep -q "mesh: read from .*naca0012_small_v41.msh" "$work/direct2.txt" || fail "aeroserv mesh FILE.msh: source"

# overrides change the generated mesh
"$exe" mesh --set mesh.n_surface=64 --set mesh.n_layers=10 --set mesh.cells=quad --no-png \
   --output "$work/q" > "$work/q.txt"
grep -q "nodes              640" "$work/q.txt" || fail "override n_surface/n_layers"
grep -q "(0 triangles, 576 quadrilaterals)" "$work/q.txt" || fail "quads"

# bad input: clear messages naming file, line, key and value; exit status 1
printf '[mesh]\nn_surface = 12\n' > "$work/bad.ini"
if "$exe" mesh "$work/bad.ini" --output "$work/bad" 2> "$work/bad.err"; then fail "bad case accepted"; fi
grep -q "bad.ini:2: \[mesh\] n_surface = 12: out of range" "$work/bad.err" || { cat "$work/bad.err"; fail "range message"; }
if "$exe" mesh --set mesh.n_surfce=64 --output "$work/bad" 2> "$work/bad2.err"; then fail "unknown key accepted"; fi
grep -q "command line: \[mesh\] n_surfce = 64: unknown key" "$work/bad2.err" || { cat "$work/bad2.err"; fail "unknown key message"; }
if "$exe" mesh --set airfoil.name=NACA12345 --output "$work/bad" 2> "$work/bad3.err"; then fail "bad airfoil accepted"; fi
grep -q "NACA12345" "$work/bad3.err" || { cat "$work/bad3.err"; fail "airfoil message"; }
if "$exe" mesh --set mesh.source=file --set mesh.file=/nonexistent.su2 --output "$work/bad" 2> "$work/bad4.err"; then fail "missing mesh accepted"; fi
grep -q "/nonexistent.su2: cannot open" "$work/bad4.err" || { cat "$work/bad4.err"; fail "missing file message"; }
# an output directory that cannot be created
touch "$work/file"
if "$exe" mesh --output "$work/file/sub" --no-png 2> "$work/bad5.err"; then fail "bad output dir accepted"; fi
grep -q "cannot create the directory" "$work/bad5.err" || { cat "$work/bad5.err"; fail "output dir message"; }
echo "aeroserv mesh tests passed"
