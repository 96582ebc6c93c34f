#!/bin/sh
# Upper-surface rows (trailing edge to leading edge, in wall order) of each wall Cp file.
set -eu
d=${1:-results/fig6}
for f in "$d"/wall_cp_phase_*.csv; do
  awk -F, 'NR>1 { x[NR]=$2; c[NR]=$4; if (!seen || $2 < xm) { xm=$2; le=NR; seen=1 } }
           END { for (i = 2; i <= le; i++) print x[i], -c[i] }' "$f" > "${f%.csv}.upper"
done
