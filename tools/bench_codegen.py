#!/usr/bin/env python3
"""Times the step of the generated C and C++ observers (and observer-based controllers) against
the Rust runtime's step on the same designs, in the same run (issue #13's bench).

For each design file (the lesson's 2-DOF arm and the 14-state Panda, observer only and with the
controller) the script
  1. runs `luenberger generate FILE --lang c,cpp --json` (release build) into a temporary
     directory and keeps the printed deployment data;
  2. writes a small timing harness per language that includes the generated code unchanged and
     runs the loop below, and compiles it twice: with the optimisation level of the generated
     self-tests' build line (`-O2`), and as a release build (`-O3 -DNDEBUG`, CMake's Release
     default, which is also what `cargo --release` is to Rust: opt-level 3, no debug
     assertions). C gets `-std=c99 -ffp-contract=off`, C++ `-std=c++17 -I/usr/include/eigen3`;
     no -march, as the Rust build. The generated `.c` is compiled as its own translation unit, as
     a user links it (no LTO), so the C step is one call per period;
  3. runs the release example `time_step` of luenberger-codegen on the same deployment data: the
     fixed-size `luenberger_runtime::Observer` / `ObserverController` (what the generated Rust
     target builds) and the run-time-sized `DynObserver` / `DynObserverController`.

The fixed-size Rust step is timed twice. "rust" is the plain loop: the step inlines into it and
the estimate stays in registers from one period to the next, which no caller of the C API can
have (its state is a caller-owned struct in memory, and the step is a call into another
translation unit). "rust-mem" passes the observer through `black_box(&mut ...)` every period, so
its state goes through memory around each step (the step itself still inlines), as it does when
the step runs once per sample from a control task (the example `time_step_mem`, a separate
program: a second call of the controller's step in one program changes how the compiler inlines
the first). Both ratios are printed: to "rust" (the Rust step's best case) and to "rust-mem"
(like with like for the C caller).

The loop, identical in the three languages: STEPS periods cycling over the finite rows of the
generated self-test's input sequence; each period one `update(y, u)` (or the controller's
`step(y)`) and the first entry of the raw estimate (or of the command) added to a checksum. The
best of REPEAT runs is kept; ns/step and the ratios to the two fixed-size Rust timings are printed, and
the checksums, which must agree (same arithmetic), are compared.

Runs are short and many (default 20 000 periods, best of 50) so that the best run is one the
scheduler left alone on a shared machine, and the variants of a design are run in turn, ROUNDS
times (default 5), keeping each one's best: on a loaded machine the load drifts within seconds,
and interleaving puts every variant through the same spells of it before they are compared.
The VM this was written on also runs in two speed spells, seconds long, about 1.5x apart; a
variant that missed the fast one in every round shows a ratio that is only the machine's. So a
second table gives, per cell, the median over the rounds of the ratio of that round's C or C++
best to the same round's Rust best (one round of one design takes about two seconds here).

Run:  python3 tools/bench_codegen.py [--steps N] [--repeat R] [--rounds K] [--cc CC] [--cxx CXX]
"""

import argparse
import json
import os
import pathlib
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
DESIGNS = [
    ("two_dof.toml", "2-DOF observer (4 states)"),
    ("two_dof_observer_controller.toml", "2-DOF observer + controller"),
    ("panda_urdf.toml", "Panda observer (14 states)"),
    ("panda_observer_controller.toml", "Panda observer + controller"),
]
C_FLAGS = ["-std=c99", "-ffp-contract=off"]
CXX_FLAGS = ["-std=c++17", "-I/usr/include/eigen3"]
# (label, optimisation flags): the self-tests' build line, and a release build.
PROFILES = [("O2", ["-O2"]), ("O3", ["-O3", "-DNDEBUG"])]
# Relative agreement required of the checksums (the sums of one entry of every period's estimate
# or command). The C runs the runtime's operations in its order; Eigen may group a product's sums
# differently, so only rounding separates them.
CHECKSUM_RTOL = 1e-9


def lit(v):
    return repr(float(v))


def rows(name, m, ctype):
    body = ",\n".join("    { " + ", ".join(lit(v) for v in r) + " }" for r in m)
    return f"static const {ctype} {name}[][{len(m[0])}] = {{\n{body}\n}};\n"


def finite_rows(t):
    ys, us = [], []
    for y, u in zip(t["ys"], t["us"]):
        if any(v is None for v in y):
            break
        ys.append(y)
        us.append(u)
    return ys, us


def c_harness(spec, ctl):
    n = spec["names"]["snake"]
    t = spec["selftest_f64"]
    ys, us = finite_rows(t)
    # -std=c99 hides clock_gettime without a POSIX feature macro (the harness only; the
    # generated code stays plain C99).
    src = [f'#define _POSIX_C_SOURCE 199309L\n#include "{n}_observer.h"\n#include <stdio.h>\n#include <stdlib.h>\n#include <time.h>\n']
    src.append(rows("YS", ys, "double"))
    src.append(rows("US", us, "double"))
    src.append("static const double RESET[] = { " + ", ".join(lit(v) for v in t["reset"]) + " };\n")
    src.append(f"#define ROWS {len(ys)}\n")
    if ctl:
        body = f"""
        {n}_controller ctl;
        double u[{spec['nu']}];
        int sat[{spec['nu']}];
        {n}_controller_init(&ctl);
        {n}_observer_reset(&ctl.observer, RESET);
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (k = 0; k < steps; ++k) {{
            {n}_controller_step(&ctl, YS[k % ROWS], u, sat);
            acc += u[0];
        }}
        clock_gettime(CLOCK_MONOTONIC, &t1);"""
    else:
        body = f"""
        {n}_observer obs;
        double x[{spec['nx']}];
        {n}_observer_init(&obs);
        {n}_observer_reset(&obs, RESET);
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (k = 0; k < steps; ++k) {{
            {n}_observer_update(&obs, YS[k % ROWS], US[k % ROWS]);
            {n}_observer_estimate(&obs, x);
            acc += x[0];
        }}
        clock_gettime(CLOCK_MONOTONIC, &t1);"""
    src.append(f"""
int main(int argc, char **argv) {{
    long steps = atol(argv[1]), k;
    int repeat = atoi(argv[2]), r;
    double best = 1e300, acc = 0;
    for (r = 0; r < repeat; ++r) {{
        struct timespec t0, t1;
        double dt;
        acc = 0;{body}
        dt = (double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec);
        if (dt < best) best = dt;
    }}
    printf("%.6f %.17g\\n", best / (double)steps, acc);
    return 0;
}}
""")
    return "".join(src)


def cpp_harness(spec, ctl):
    n = spec["names"]["snake"]
    t = spec["selftest_f64"]
    ys, us = finite_rows(t)
    src = [f'#include "{n}_observer.hpp"\n#include <chrono>\n#include <cstdio>\n#include <cstdlib>\n']
    src.append(rows("YS", ys, "double"))
    src.append(rows("US", us, "double"))
    src.append("static const double RESET[] = { " + ", ".join(lit(v) for v in t["reset"]) + " };\n")
    src.append(f"static const int ROWS = {len(ys)};\nusing namespace {n};\n")
    src.append("""
template <int N>
Eigen::Matrix<Scalar, N, 1> vec(const double* p) { return Eigen::Map<const Eigen::Matrix<Scalar, N, 1>>(p); }
""")
    if ctl:
        body = """
    std::vector<Output> ys;
    for (int i = 0; i < ROWS; ++i) ys.push_back(vec<NY>(YS[i]));
    Controller ctl;
    ctl.observer().reset(vec<NX>(RESET));
    auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) {
      const Command c = ctl.step(ys[k % ROWS]);
      acc += c.u[0];
    }
    auto t1 = std::chrono::steady_clock::now();"""
    else:
        body = """
    std::vector<Output> ys;
    std::vector<Input> us;
    for (int i = 0; i < ROWS; ++i) { ys.push_back(vec<NY>(YS[i])); us.push_back(vec<NU>(US[i])); }
    Observer obs;
    obs.reset(vec<NX>(RESET));
    auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) {
      obs.update(ys[k % ROWS], us[k % ROWS]);
      acc += obs.estimate()[0];
    }
    auto t1 = std::chrono::steady_clock::now();"""
    src.append("#include <vector>\n")
    src.append(f"""
int main(int argc, char** argv) {{
  const long steps = std::atol(argv[1]);
  const int repeat = std::atoi(argv[2]);
  double best = 1e300, acc = 0;
  for (int r = 0; r < repeat; ++r) {{
    acc = 0;{body}
    const double dt = std::chrono::duration<double, std::nano>(t1 - t0).count();
    if (dt < best) best = dt;
  }}
  std::printf("%.6f %.17g\\n", best / double(steps), acc);
  return 0;
}}
""")
    return "".join(src)


def run(cmd, cwd=None):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed:\n{r.stdout}\n{r.stderr}")
    return r.stdout


def version(cmd):
    try:
        return subprocess.run([cmd, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        return "?"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=20_000, help="periods per timed run")
    ap.add_argument("--repeat", type=int, default=50, help="timed runs per variant; the best is kept")
    ap.add_argument("--rounds", type=int, default=5, help="interleaved rounds over the variants; each keeps its best")
    ap.add_argument("--cc", default=os.environ.get("CC", "cc"))
    ap.add_argument("--cxx", default=os.environ.get("CXX", "c++"))
    args = ap.parse_args()
    if args.steps <= 0 or args.repeat <= 0 or args.rounds <= 0:
        sys.exit("--steps, --repeat and --rounds must be positive")
    for tool in (args.cc, args.cxx, "cargo"):
        if shutil.which(tool) is None:
            sys.exit(f"{tool} not found")
    if not pathlib.Path("/usr/include/eigen3/Eigen/Dense").exists():
        sys.exit("Eigen not found at /usr/include/eigen3 (Debian: libeigen3-dev)")
    run(["cargo", "build", "--release", "-q", "-p", "luenberger-cli", "-p", "luenberger-codegen",
         "--bin", "luenberger", "--example", "time_step", "--example", "time_step_mem"], cwd=ROOT)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release"
    cli, timer = target / "luenberger", target / "examples" / "time_step"
    timer_mem = target / "examples" / "time_step_mem"
    results = []
    with tempfile.TemporaryDirectory(prefix="luenberger-bench-codegen-") as tmp:
        tmp = pathlib.Path(tmp)
        for design, label in DESIGNS:
            out = tmp / design.replace(".toml", "")
            spec = json.loads(run([str(cli), "generate", str(ROOT / "examples" / design), "--lang", "c,cpp",
                                   "--out", str(out), "--json"]))["spec"]
            spec_path = out / "spec.json"
            spec_path.write_text(json.dumps({"spec": spec}))
            ctl = spec.get("controller") is not None
            n = spec["names"]["snake"]
            (out / "c" / "bench.c").write_text(c_harness(spec, ctl))
            (out / "cpp" / "bench.cpp").write_text(cpp_harness(spec, ctl))
            for tag, opt in PROFILES:
                run([args.cc, *C_FLAGS, *opt, f"{n}_observer.c", "bench.c", "-lm", "-o", f"bench_{tag}"],
                    cwd=out / "c")
                run([args.cxx, *CXX_FLAGS, *opt, "bench.cpp", "-o", f"bench_{tag}"], cwd=out / "cpp")
            kind = "controller" if ctl else "observer"
            row = {"design": label, "step": f"{kind} step"}
            sums = {}

            def keep(key, ns):
                row[key] = min(row.get(key, float("inf")), ns)

            same_round = {f"{lang}_{tag}": [] for tag, _ in PROFILES for lang in ("c", "cpp")}
            for _ in range(args.rounds):
                rust = json.loads(run([str(timer), str(spec_path), "--steps", str(args.steps),
                                       "--repeat", str(args.repeat)]))
                keep("rust_fixed_ns", rust[f"fixed_{kind}_ns"])
                mem = json.loads(run([str(timer_mem), str(spec_path), "--steps", str(args.steps),
                                      "--repeat", str(args.repeat)]))
                keep("rust_mem_ns", mem[f"fixed_{kind}_ns_mem"])
                sums["rust_mem"] = mem[f"fixed_{kind}_checksum_mem"]
                keep("rust_dyn_ns", rust[f"dyn_{kind}_ns"])
                sums["rust"], sums["rust_dyn"] = rust[f"fixed_{kind}_checksum"], rust[f"dyn_{kind}_checksum"]
                for tag, _ in PROFILES:
                    for lang in ("c", "cpp"):
                        ns, acc = run([str(out / lang / f"bench_{tag}"), str(args.steps), str(args.repeat)]).split()
                        keep(f"{lang}_{tag}_ns", float(ns))
                        same_round[f"{lang}_{tag}"].append(float(ns) / rust[f"fixed_{kind}_ns"])
                        sums[f"{lang}_{tag}"] = float(acc)
            for tag, _ in PROFILES:
                for lang in ("c", "cpp"):
                    row[f"{lang}_{tag}_over_rust"] = row[f"{lang}_{tag}_ns"] / row["rust_fixed_ns"]
                    row[f"{lang}_{tag}_over_rust_median"] = statistics.median(same_round[f"{lang}_{tag}"])
                    row[f"{lang}_{tag}_over_rust_mem"] = row[f"{lang}_{tag}_ns"] / row["rust_mem_ns"]
            ref = sums["rust"]
            row["checksums_agree"] = all(abs(v - ref) <= CHECKSUM_RTOL * max(abs(ref), 1.0) for v in sums.values())
            row["checksums"] = sums
            results.append(row)
    print(f"machine: {platform.machine()}, load average {os.getloadavg()[0]:.2f}; "
          f"{args.steps} steps, best of {args.repeat}, {args.rounds} interleaved rounds")
    print(f"C:   {version(args.cc)}; {args.cc} {' '.join(C_FLAGS)} + O2: -O2, O3: -O3 -DNDEBUG")
    print(f"C++: {version(args.cxx)}; {args.cxx} {' '.join(CXX_FLAGS)} + the same (Eigen fixed-size)")
    print("Rust: luenberger-runtime, cargo --release (fixed-size Observer / ObserverController, in the loop and with"
          " the state through memory each period; Dyn* for reference)")
    print("ratios: to rust / to rust-mem")
    cols = [f"{lang}-{tag}" for tag, _ in PROFILES for lang in ("C", "C++")]
    print(f"{'design':30} {'step':16} {'rust':>7} {'mem':>7} {'dyn':>7} " + " ".join(f"{c:>18}" for c in cols) + "  sums")
    print(f"{'':30} {'':16} {'ns':>7} {'ns':>7} {'ns':>7} " + " ".join(f"{'ns (ratios)':>18}" for _ in cols))
    for r in results:
        cells = [f"{r[f'{lang}_{tag}_ns']:6.1f} ({r[f'{lang}_{tag}_over_rust']:4.2f}/{r[f'{lang}_{tag}_over_rust_mem']:4.2f})"
                 for tag, _ in PROFILES for lang in ("c", "cpp")]
        print(f"{r['design']:30} {r['step']:16} {r['rust_fixed_ns']:7.1f} {r['rust_mem_ns']:7.1f} {r['rust_dyn_ns']:7.1f} "
              + " ".join(f"{c:>18}" for c in cells)
              + f"  {'agree' if r['checksums_agree'] else 'DIFFER'}")
    print("median over the rounds of the same-round ratio to the in-loop Rust step (each round's C or C++")
    print("best against the same round's Rust best, so both ran in the same spell of the machine):")
    print(f"{'design':30} " + " ".join(f"{c:>8}" for c in cols))
    for r in results:
        print(f"{r['design']:30} " + " ".join(f"{r[f'{lang}_{tag}_over_rust_median']:8.2f}"
                                              for tag, _ in PROFILES for lang in ("c", "cpp")))
    print(json.dumps(results))
    if not all(r["checksums_agree"] for r in results):
        sys.exit("checksums differ between languages")


if __name__ == "__main__":
    main()
