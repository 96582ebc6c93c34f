#!/bin/sh
# Compare the learning periods of two aeroserv closedloop runs of one case made with
# different flow steps (issue 11): the largest difference of the raw and of the filtered
# sensor over the learning samples, each as a fraction of its peak in the second run; the
# same over every flow-step instant the two runs share (from closedloop_steps.csv); and
# the largest difference of the first ten commands after the engagement.
#
#   validation/compare_learning.sh RUN_DIR_A RUN_DIR_B [LEARNING_SAMPLES]   (default 24)
set -eu
a=$1 b=$2 n=${3:-24}
for d in "$a" "$b"; do
  [ -f "$d/closedloop_samples.csv" ] || { echo "compare_learning: no $d/closedloop_samples.csv" >&2; exit 1; }
done
awk -F, -v n="$n" '
  FNR == 1 { f++; for (i = 1; i <= NF; i++) col[$i] = i; next }
  { k = $(col["k"]) + 0
    y[f, k] = $(col["y"]); yf[f, k] = $(col["y_filtered"]); u[f, k] = $(col["command_deg"]) }
  END {
    for (k = 0; k < n; k++) {
      d = y[1, k] - y[2, k]; if (d < 0) d = -d; if (d > dy) dy = d
      m = y[2, k]; if (m < 0) m = -m; if (m > my) my = m
      d = yf[1, k] - yf[2, k]; if (d < 0) d = -d; if (d > df) df = d
      m = yf[2, k]; if (m < 0) m = -m; if (m > mf) mf = m
    }
    for (k = n; k < n + 10; k++) {
      d = u[1, k] - u[2, k]; if (d < 0) d = -d; if (d > du) du = d
      m = u[2, k]; if (m < 0) m = -m; if (m > mu) mu = m
    }
    printf "learning samples 0-%d:    raw sensor %.2f %%, filtered %.2f %% of the peak\n", n - 1, 100 * dy / my, 100 * df / mf
    printf "commands %d-%d:          %.2f %% of the peak\n", n, n + 9, (mu > 0 ? 100 * du / mu : 0)
  }' "$a/closedloop_samples.csv" "$b/closedloop_samples.csv"
if [ -f "$a/closedloop_steps.csv" ] && [ -f "$b/closedloop_steps.csv" ]; then
  # the learning period ends at the time of sample n
  te=$(awk -F, 'NR == 3 { print $3 }' "$a/closedloop_samples.csv")
  awk -F, -v tend="$(awk -v t="$te" -v n="$n" 'BEGIN { print t * n }')" '
    FNR == 1 { f++; next }
    { t = sprintf("%.6f", $2); if ($2 + 0 > tend + 1e-6) next
      if (f == 1) { ya[t] = $8; fa[t] = $9 } else if (t in ya) {
        d = ya[t] - $8; if (d < 0) d = -d; if (d > dy) dy = d
        m = $8; if (m < 0) m = -m; if (m > my) my = m
        d = fa[t] - $9; if (d < 0) d = -d; if (d > df) df = d
        m = $9; if (m < 0) m = -m; if (m > mf) mf = m; c++ } }
    END { printf "%d shared flow steps:      raw sensor %.2f %%, filtered %.2f %% of the peak\n", c, 100 * dy / my, 100 * df / mf }
  ' "$a/closedloop_steps.csv" "$b/closedloop_steps.csv"
fi
