#!/bin/sh
# Split results/steady_naca0012.csv into the two series that plot_steady.gp draws.
set -eu
d=${1:-results}
awk -F, 'NR>1 && $1 ~ /O-mesh/ && $1 ~ /R = 25 c/ && $1 !~ /blunt/ {
           h = 1/sqrt($2); if ($3 == 0.80) a[h] = $4; else b[h] = $4 }
         END { for (h in a) print h, a[h], b[h] }' "$d/steady_naca0012.csv" | sort -g > "$d/steady_grid.dat"
awk -F, 'NR>1 && $1 ~ /O-mesh 256x/ && $1 !~ /blunt/ {
           split($1, p, "R = "); r = p[2] + 0; x = 1/r; if ($3 == 0.80) a[x] = $4; else b[x] = $4 }
         END { for (x in a) print x, a[x], b[x] }' "$d/steady_naca0012.csv" | sort -g > "$d/steady_farfield.dat"
