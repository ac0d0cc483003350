#!/usr/bin/env bash
# The CI fuzz step (issue #15), also for a local run before a commit: builds the seven cargo-fuzz
# targets and runs each for a fixed number of inputs from a copy of its committed corpus, with a
# fixed seed (see the comment in .ci/run). Run from anywhere: bash fuzz/run_ci.sh
set -euo pipefail
cd "$(dirname "$0")/.."
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null || cargo +nightly install cargo-fuzz --version '^0.13' --locked
cargo +nightly fuzz build -s none
declare -A fuzz_runs=([design_file]=100000 [discretize]=140000 [linearize]=2000 [observability]=20000
  [observer_gain]=70000 [place]=50000 [urdf]=17000)
for target in $(cargo +nightly fuzz list); do
  runs=$(( ${fuzz_runs[$target]:-10000} * ${FUZZ_RUNS_SCALE:-1} ))
  corpus=$(mktemp -d)
  cp -r "fuzz/corpus/$target/." "$corpus/"
  cargo +nightly fuzz run -s none "$target" "$corpus" -- -runs="$runs" -max_total_time=60 \
    -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
done
