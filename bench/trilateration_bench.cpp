// Trilateration solve time for 3, 8 and 32 beacons (linear LSQ and Gauss-Newton refinement).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace {

using namespace indoorfuse;

std::vector<trilateration::RangeObservation> make_observations(int n, Rng& rng) {
  std::vector<trilateration::RangeObservation> obs;
  const Vec2 truth{Real(1.3), Real(-0.7)};
  for (int i = 0; i < n; ++i) {
    const Real angle = 2 * kPi * static_cast<Real>(i) / static_cast<Real>(n);
    const Vec2 anchor = Vec2{std::cos(angle), std::sin(angle)} * Real(8);
    const Real range = (anchor - truth).norm() + rng.gaussian(0, Real(0.3));
    obs.push_back({anchor, range, Real(0.09)});
  }
  return obs;
}

void BM_Trilaterate(benchmark::State& state, bool gauss_newton) {
  Rng rng(1);
  const auto obs = make_observations(static_cast<int>(state.range(0)), rng);
  trilateration::TrilaterationConfig config;
  config.gauss_newton = gauss_newton;
  // The noisy ranges would fail the pairwise circle test now and then; it is timed on its own.
  config.check_intersections = false;
  trilateration::TrilaterationResult result;
  Status st = Status::kOk;
  for (auto _ : state) {
    st = trilateration::trilaterate(
        config, Span<const trilateration::RangeObservation>(obs.data(), obs.size()), &result);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(result.position_m);
  }
  if (st != Status::kOk) state.SkipWithError("solve failed");
  state.counters["gn_iterations"] = result.iterations;
}

void BM_PairwiseCircleTest(benchmark::State& state) {
  Rng rng(1);
  auto obs = make_observations(static_cast<int>(state.range(0)), rng);
  for (auto& o : obs) o.range_m += Real(1);  // make every pair intersect: the full O(N^2) scan
  for (auto _ : state) {
    const Status st = trilateration::check_pairwise_intersections(
        Span<const trilateration::RangeObservation>(obs.data(), obs.size()), Real(1e-3));
    benchmark::DoNotOptimize(st);
  }
}
BENCHMARK(BM_PairwiseCircleTest)->Arg(3)->Arg(8)->Arg(32);

void BM_TrilaterateLinear(benchmark::State& state) { BM_Trilaterate(state, false); }
void BM_TrilaterateGaussNewton(benchmark::State& state) { BM_Trilaterate(state, true); }

BENCHMARK(BM_TrilaterateLinear)->Arg(3)->Arg(8)->Arg(32);
BENCHMARK(BM_TrilaterateGaussNewton)->Arg(3)->Arg(8)->Arg(32);

}  // namespace


