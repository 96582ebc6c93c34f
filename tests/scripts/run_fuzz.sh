#!/bin/sh
# run_fuzz.sh TARGET CORPUS WORKDIR SECONDS: run a libFuzzer target on a copy of its
# corpus (the source tree stays untouched); any crash fails the test.
set -eu
target=$1 corpus=$2 work=$3 secs=$4
rm -rf "$work"
mkdir -p "$work/corpus" "$work/artifacts"
cp "$corpus"/* "$work/corpus/"
cd "$work"
"$target" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" corpus
