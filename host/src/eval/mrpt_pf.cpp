// MRPT's CParticleFilter on indoorfuse's benchmark model: 2-D position particles, a step of
// 0.7 m along a heading with Gaussian heading and length noise, a Gaussian fix likelihood
// (sigma 2 m) and systematic resampling after every update (BETA above 1), the same work per
// step as indoorfuse's seed preset. Built only when CMake finds mrpt-bayes.
//
// Two numerics, so that the comparison can be read both ways:
// - as shipped: MRPT's own, double particles, exact Gaussians from MRPT's generator and libm
//   cos/sin per particle (what an MRPT user writes);
// - the same numerics as indoorfuse's seed preset: float particles, xoshiro128+ draws whose four
//   nibble sums give the quantised (Irwin-Hall) heading and length noise, and the rotation and
//   length tabulated once per step at its 61 levels; only the framework differs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <mrpt/bayes/CParticleFilter.h>
#include <mrpt/bayes/CParticleFilterData.h>
#include <mrpt/random/RandomGenerators.h>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/host/eval/speed_bench.hpp"

namespace indoorfuse::host {
namespace {

template <typename T>
struct PedestrianState {
  T x = 0;
  T y = 0;
};

template <typename T>
using ParticleData = mrpt::bayes::CParticleFilterData<PedestrianState<T>, mrpt::bayes::particle_storage_mode::VALUE>;

/// kSameNumerics: indoorfuse's float state and quantised noise; otherwise MRPT's own.
template <bool kSameNumerics>
class MrptPedestrianFilter
    : public ParticleData<std::conditional_t<kSameNumerics, float, double>>,
      public mrpt::bayes::CParticleFilterDataImpl<
          MrptPedestrianFilter<kSameNumerics>,
          typename ParticleData<std::conditional_t<kSameNumerics, float, double>>::CParticleList> {
  using T = std::conditional_t<kSameNumerics, float, double>;

 public:
  using ParticleData<T>::m_particles;  // public, as in the base: MRPT's CRTP helpers read it
  explicit MrptPedestrianFilter(std::size_t n) {
    m_particles.resize(n);
    auto& rng = mrpt::random::getRandomGenerator();
    for (auto& p : m_particles) {
      const double r = std::sqrt(rng.drawUniform(0, 1));
      const double a = rng.drawUniform(0, 2 * M_PI);
      p.d.x = static_cast<T>(1 + r * std::cos(a));
      p.d.y = static_cast<T>(1 + r * std::sin(a));
      p.log_w = 0;
    }
  }
  // The step and the fix of the current iteration (MRPT's action/observation objects are not
  // needed for this model).
  double step_length = 0.7;
  double heading = 0;
  double fix_x = 0;
  double fix_y = 0;
  double fix_sigma = 2;

 protected:
  void prediction_and_update_pfStandardProposal(
      const mrpt::obs::CActionCollection*, const mrpt::obs::CSensoryFrame*,
      const mrpt::bayes::CParticleFilter::TParticleFilterOptions&) override {
    const double k = -0.5 / (fix_sigma * fix_sigma);
    if constexpr (kSameNumerics) {
      // One 32-bit draw per particle: nibble sums 0..60 for heading and length, each level's
      // rotation and length looked up (the tables cost 61 cos/sin per step, not per particle).
      constexpr int kLevels = 61;
      constexpr float kScale = 1.0f / 9.21954445729288731f;  // 1 / sqrt(4 * 255 / 12)
      float cos_at[kLevels], sin_at[kLevels], length_at[kLevels];
      for (int q = 0; q < kLevels; ++q) {
        const float level = static_cast<float>(q - 30) * kScale;
        cos_at[q] = std::cos(static_cast<float>(heading) + 0.1f * level);
        sin_at[q] = std::sin(static_cast<float>(heading) + 0.1f * level);
        length_at[q] = static_cast<float>(step_length) + 0.1f * level;
      }
      const float kf = static_cast<float>(k), fx = static_cast<float>(fix_x), fy = static_cast<float>(fix_y);
      for (auto& p : m_particles) {
        const std::uint32_t u = rng_.next_u32();
        const std::uint32_t pairs = (u & 0x0F0F0F0Fu) + ((u >> 4) & 0x0F0F0F0Fu);
        const std::uint32_t quads = (pairs & 0x00FF00FFu) + ((pairs >> 8) & 0x00FF00FFu);
        const float l = length_at[quads >> 16];
        p.d.x += l * cos_at[quads & 0xFFFFu];
        p.d.y += l * sin_at[quads & 0xFFFFu];
        const float dx = p.d.x - fx, dy = p.d.y - fy;
        p.log_w += static_cast<double>(kf * (dx * dx + dy * dy));
      }
    } else {
      auto& rng = mrpt::random::getRandomGenerator();
      for (auto& p : m_particles) {
        const double h = heading + 0.1 * rng.drawGaussian1D_normalized();
        const double l = step_length + 0.1 * rng.drawGaussian1D_normalized();
        p.d.x += l * std::cos(h);
        p.d.y += l * std::sin(h);
        const double dx = p.d.x - fix_x;
        const double dy = p.d.y - fix_y;
        p.log_w += k * (dx * dx + dy * dy);
      }
    }
  }

 private:
  Rng rng_{9};
};

template <bool kSameNumerics>
double time_mrpt(std::size_t particles, std::size_t steps, int repetitions) {
  std::vector<double> runs;
  for (int rep = 0; rep < repetitions; ++rep) {
    mrpt::random::getRandomGenerator().randomize(9);
    MrptPedestrianFilter<kSameNumerics> filter(particles);
    mrpt::bayes::CParticleFilter pf;
    pf.m_options.PF_algorithm = mrpt::bayes::CParticleFilter::pfStandardProposal;
    pf.m_options.resamplingMethod = mrpt::bayes::CParticleFilter::prSystematic;
    pf.m_options.BETA = 1.1;  // ESS is always below: resample after every update, as the seed
    double tx = 1, ty = 1;
    auto& rng = mrpt::random::getRandomGenerator();
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < steps; ++k) {
      filter.heading += 0.05;
      tx += 0.7 * std::cos(filter.heading);
      ty += 0.7 * std::sin(filter.heading);
      filter.fix_x = tx + rng.drawGaussian1D_normalized();
      filter.fix_y = ty + rng.drawGaussian1D_normalized();
      pf.executeOn(filter, nullptr, nullptr);
    }
    const auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                   static_cast<double>(steps * particles));
  }
  std::sort(runs.begin(), runs.end());
  return runs[runs.size() / 2];
}

}  // namespace

bool have_mrpt() { return true; }

std::optional<double> mrpt_ns_per_particle(std::size_t particles, std::size_t steps, int repetitions) {
  return time_mrpt<false>(particles, steps, repetitions);
}

std::optional<double> mrpt_same_numerics_ns_per_particle(std::size_t particles, std::size_t steps, int repetitions) {
  return time_mrpt<true>(particles, steps, repetitions);
}

}  // namespace indoorfuse::host
