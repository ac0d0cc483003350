// The luenberger-runtime observer step written with Eigen fixed-size matrices, timed the same way
// as crates/luenberger-runtime/examples/step_timing.rs, on the same numbers (same generator), plus
// a measurement of this CPU's peak FMA throughput for the FLOP-bound figure.
//
// Build (tools/eigen_bench/run.sh does it): g++ -O3 -march=native -DNDEBUG -I/usr/include/eigen3
// Prints `name value` lines: ns/step for each variant, `check_*` sums of the estimate after 1000
// steps (to confirm both programs compute the same thing) and `peak_gflops_f64/f32`.
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>

namespace {

// Same formula as crates/luenberger-runtime/benches/fixtures.rs.
double entry(int seed, int i, int j) { return double((i * 31 + j * 17 + seed * 7) % 23) / 22.0 * 2.0 - 1.0; }

template <int R, int C>
Eigen::Matrix<double, R, C> matrix(int seed, double scale) {
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = scale * entry(seed, i, j);
  return m;
}

// Keeps the compiler from treating *p as known or the loop as removable (like Rust's black_box).
template <typename T>
inline void escape(T const* p) {
  asm volatile("" : : "g"(p) : "memory");
}

constexpr int kSamples = 64;
constexpr int kChunks = 300;

template <typename F>
double time_steps(int steps, F&& step) {
  double best = std::numeric_limits<double>::infinity();
  for (int c = 0; c < kChunks; ++c) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) step(k);
    auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / steps);
  }
  return best;
}

enum class Variant { Dense, Fused };

template <typename T, int NX, int NU, int NY>
void run(const char* name, int steps) {
  using MX = Eigen::Matrix<T, NX, NX>;
  using VX = Eigen::Matrix<T, NX, 1>;
  using VU = Eigen::Matrix<T, NU, 1>;
  using VY = Eigen::Matrix<T, NY, 1>;
  const Eigen::Matrix<double, NX, NX> a = matrix<NX, NX>(1, 0.5 / NX);
  const Eigen::Matrix<double, NX, NU> b = matrix<NX, NU>(2, 0.1);
  const Eigen::Matrix<double, NY, NX> c = matrix<NY, NX>(3, 1.0 / NX);
  const Eigen::Matrix<double, NX, NY> l = matrix<NX, NY>(4, 0.2 / NY);
  // Fused products formed in double, as the runtime's deploy path does, then rounded once.
  const MX A = a.template cast<T>(), F = (a - l * c).template cast<T>();
  const Eigen::Matrix<T, NX, NU> B = b.template cast<T>();
  const Eigen::Matrix<T, NY, NX> C = c.template cast<T>();
  const Eigen::Matrix<T, NX, NY> L = l.template cast<T>();
  VU u0;
  VY y0;
  for (int i = 0; i < NU; ++i) u0(i) = T(0.1 * entry(7, i, 0));
  for (int i = 0; i < NY; ++i) y0(i) = T(0.1 * entry(8, i, 0));
  const VX w = VX::Zero();
  VY ys[kSamples];
  VU us[kSamples];
  for (int k = 0; k < kSamples; ++k) {
    for (int i = 0; i < NY; ++i) ys[k](i) = T(0.01 * entry(5, k, i));
    for (int i = 0; i < NU; ++i) us[k](i) = T(0.01 * entry(9, k, i));
  }
  for (Variant v : {Variant::Dense, Variant::Fused}) {
    VX x = VX::Zero();
    auto step = [&](int k) {
      const VY& y = ys[k % kSamples];
      const VU& u = us[k % kSamples];
      escape(&y);
      escape(&u);
      if (v == Variant::Dense) {
        // The lesson's formula with the operating point: A x + B u + L (y − C x) (D = 0).
        x = A * x + B * (u - u0) + L * ((y - y0) - C * x) + w;
      } else {
        // The runtime's evaluation: (A − L C) x + B u + L y (D = 0, so B − L D = B).
        x = F * x + B * (u - u0) + L * (y - y0) + w;
      }
    };
    const double ns = time_steps(steps, step);
    escape(&x);
    // Check value: sum of the estimate after exactly 1000 steps from zero.
    x = VX::Zero();
    for (int k = 0; k < 1000; ++k) step(k);
    std::printf("eigen_%s_%s %.3f\n", v == Variant::Dense ? "dense" : "fused", name, ns);
    std::printf("check_eigen_%s_%s %.12e\n", v == Variant::Dense ? "dense" : "fused", name, double(x.sum()));
  }
}

// Peak FMA throughput: kAcc independent chains of vector FMAs, so neither latency nor memory
// limits it. Returns GFLOP/s (2 flops per lane per FMA).
template <typename T, int Lanes>
double peak_gflops() {
  typedef T V __attribute__((vector_size(sizeof(T) * Lanes)));
  constexpr int kAcc = 16;
  constexpr long kIters = 2000000;
  V acc[kAcc];
  V mul, add;
  for (int i = 0; i < Lanes; ++i) {
    mul[i] = T(0.999999);
    add[i] = T(1e-7);
  }
  for (int k = 0; k < kAcc; ++k)
    for (int i = 0; i < Lanes; ++i) acc[k][i] = T(k + 1);
  double best = std::numeric_limits<double>::infinity();
  for (int rep = 0; rep < 30; ++rep) {
    escape(&mul);
    auto t0 = std::chrono::steady_clock::now();
    for (long it = 0; it < kIters; ++it) {
#pragma GCC unroll 16
      for (int k = 0; k < kAcc; ++k) acc[k] = acc[k] * mul + add;
    }
    auto t1 = std::chrono::steady_clock::now();
    escape(&acc);
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return 2.0 * Lanes * kAcc * double(kIters) / best / 1e9;
}

}  // namespace

int main() {
  run<double, 4, 2, 2>("2dof_f64", 50000);
  run<float, 4, 2, 2>("2dof_f32", 50000);
  run<double, 14, 7, 7>("7dof_f64", 10000);
  run<float, 14, 7, 7>("7dof_f32", 10000);
  std::printf("peak_gflops_f64 %.2f\n", std::max(peak_gflops<double, 4>(), peak_gflops<double, 8>()));
  std::printf("peak_gflops_f32 %.2f\n", std::max(peak_gflops<float, 8>(), peak_gflops<float, 16>()));
  return 0;
}
