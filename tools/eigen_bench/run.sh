#!/usr/bin/env bash
# Times the luenberger-runtime observer step against the same step written with Eigen fixed-size
# matrices, in one run, and prints ns/step, our/Eigen ratios, the FLOP count per step and the
# FLOP-bound time on this CPU (FLOPs / measured peak FMA throughput).
#
#   bash tools/eigen_bench/run.sh
#
# Both sides are compiled for this CPU: Eigen with g++ -O3 -march=native, ours with
# RUSTFLAGS="-C target-cpu=native" (a separate target dir, so the normal build is untouched).
# Installs Debian's libeigen3-dev and g++ when missing (needs root or sudo).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"

if [ ! -f /usr/include/eigen3/Eigen/Dense ] || ! command -v g++ >/dev/null; then
  echo "== installing libeigen3-dev and g++"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends libeigen3-dev g++ >/dev/null
fi
eigen_version="$(dpkg-query -W -f='${Version}' libeigen3-dev 2>/dev/null || echo unknown)"

build="$root/target/eigen_bench"
mkdir -p "$build"
g++ -O3 -march=native -DNDEBUG -std=c++17 -I/usr/include/eigen3 -o "$build/eigen_step" "$here/eigen_step.cpp"
(cd "$root" && CARGO_TARGET_DIR="$root/target/native" RUSTFLAGS="-C target-cpu=native" \
  cargo build --release -q -p luenberger-runtime --example step_timing)

echo "== running (each figure: minimum over 300 timed chunks; Eigen $eigen_version, $(g++ -dumpversion | sed 's/^/g++ /'), $(rustc --version | cut -d' ' -f1-2))"
lscpu | sed -n 's/^Model name: *//p' | sed 's/^/cpu: /'
out="$build/results.txt"
{ "$root/target/native/release/examples/step_timing"; "$build/eigen_step"; } >"$out"

awk '
  { v[$1] = $2 }
  END {
    nx["2dof"] = 4; nu["2dof"] = 2; ny["2dof"] = 2
    nx["7dof"] = 14; nu["7dof"] = 7; ny["7dof"] = 7
    printf "\n%-9s %-4s %8s %9s %9s %8s %8s %7s %8s %9s %8s\n", "system", "type", "ours ns", "eigen ns", "eigen ns", "ours/", "ours/", "FLOPs", "bound", "ours/", "check"
    printf "%-9s %-4s %8s %9s %9s %8s %8s %7s %8s %9s %8s\n", "", "", "", "(fused)", "(dense)", "fused", "dense", "/step", "ns", "bound", "rel.diff"
    split("2dof 7dof", sys, " ")
    split("f64 f32", typ, " ")
    for (s = 1; s <= 2; s++) for (t = 1; t <= 2; t++) {
      key = sys[s] "_" typ[t]
      n = nx[sys[s]]; m = nu[sys[s]]; p = ny[sys[s]]
      # Our step: (A - LC) x + (B - LD) u + L y + drift, operating point subtracted:
      # 2 n (n + m + p) multiply/add + (m + p) subtractions.
      flops = 2 * n * (n + m + p) + m + p
      peak = v["peak_gflops_" typ[t]]
      bound = flops / peak
      ours = v["ours_" key]; ef = v["eigen_fused_" key]; ed = v["eigen_dense_" key]
      c1 = v["check_ours_" key]; c2 = v["check_eigen_fused_" key]
      rd = (c1 - c2) / (c2 == 0 ? 1 : c2); if (rd < 0) rd = -rd
      printf "%-9s %-4s %8.2f %9.2f %9.2f %8.2f %8.2f %7d %8.2f %9.2f %8.1e\n", sys[s], typ[t], ours, ef, ed, ours / ef, ours / ed, flops, bound, ours / bound, rd
    }
    printf "\npeak FMA throughput measured here: f64 %.1f GFLOP/s, f32 %.1f GFLOP/s\n", v["peak_gflops_f64"], v["peak_gflops_f32"]
    printf "nalgebra SMatrix, same fused step, f64: 2dof %.2f ns, 7dof %.2f ns (ours %.2f, %.2f)\n", v["nalgebra_2dof_f64"], v["nalgebra_7dof_f64"], v["ours_2dof_f64"], v["ours_7dof_f64"]
    printf "dense = the lesson formula A x + B u + L (y - C x); fused = the runtime evaluation (A - LC) x + B u + L y.\n"
  }' "$out"
