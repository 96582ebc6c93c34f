#!/bin/sh
# How much an open-loop answer moves with the inner-iteration tolerance of dual time
# (issue 12, item 2): runs `aeroserv openloop CASE` at two settings of [openloop]
# dual_orders / dual_max_inner and prints the largest pitch difference over all steps, the
# last-period pitch amplitudes, and the unconverged-step counts of both runs.
#
#   validation/inner_tolerance.sh CASE [ORDERS_A CAP_A ORDERS_B CAP_B] [--set k=v ...]
#   (defaults 2 50 4 1000; the runs go to validation/results/inner/<case>_o<orders>)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
exe=${AEROSERV:-$root/build/aeroserv}
[ $# -ge 1 ] || { echo "usage: $0 CASE [ORDERS_A CAP_A ORDERS_B CAP_B] [--set k=v ...]" >&2; exit 2; }
case_file=$1; shift
oa=2 ca=50 ob=4 cb=1000
if [ $# -ge 4 ] && [ "${1#--}" = "$1" ]; then oa=$1 ca=$2 ob=$3 cb=$4; shift 4; fi
name=$(basename "$case_file" .ini)
out=$root/validation/results/inner
mkdir -p "$out"
for v in "$oa $ca" "$ob $cb"; do
  set -- $v "$@"
  o=$1 c=$2; shift 2
  d=$out/${name}_o$o
  echo "== $name: dual_orders = $o, dual_max_inner = $c"
  "$exe" openloop "$case_file" --set openloop.dual_orders="$o" --set openloop.dual_max_inner="$c" \
    --set output.png=false --set output.vtu=false "$@" --output "$d" > "$d.txt" 2>&1 || { cat "$d.txt"; exit 1; }
  grep "scheme         dual" "$d.txt" || true
done
a=$out/${name}_o$oa/openloop_history.csv b=$out/${name}_o$ob/openloop_history.csv
awk -F, '
  FNR == 1 { f++; next }
  f == 1 { al[FNR] = $4; ph[FNR] = $2; n = FNR; next }
  { d = al[FNR] - $4; if (d < 0) d = -d; if (d > dmax) { dmax = d; at = $2 } }
  END { printf "largest pitch difference: %.4f deg (at omega_alpha t / 2 pi = %.3f)\n", dmax, at }' "$a" "$b"
for h in "$a" "$b"; do
  awk -F, 'NR > 1 { t[NR] = $2; al[NR] = $4; n = NR }
    END { last = t[n]; lo = 1e30; hi = -1e30
          for (k = 2; k <= n; k++) if (t[k] >= last - 1) { if (al[k] < lo) lo = al[k]; if (al[k] > hi) hi = al[k] }
          printf "%s: last-period pitch amplitude %.4f deg\n", FILENAME, (hi - lo) / 2 }' "$h"
done
