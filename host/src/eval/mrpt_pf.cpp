// MRPT's CParticleFilter on indoorfuse's benchmark model: 2-D position particles, a step of
// 0.7 m along a heading with Gaussian heading and length noise, a Gaussian fix likelihood
// (sigma 2 m) and systematic resampling after every update (BETA above 1), the same work per
// step as indoorfuse's seed preset. Built only when CMake finds mrpt-bayes.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include <mrpt/bayes/CParticleFilter.h>
#include <mrpt/bayes/CParticleFilterData.h>
#include <mrpt/random/RandomGenerators.h>

#include "indoorfuse/host/eval/speed_bench.hpp"

namespace indoorfuse::host {
namespace {

struct PedestrianState {
  double x = 0;
  double y = 0;
};

using ParticleData = mrpt::bayes::CParticleFilterData<PedestrianState, mrpt::bayes::particle_storage_mode::VALUE>;

class MrptPedestrianFilter
    : public ParticleData,
      public mrpt::bayes::CParticleFilterDataImpl<MrptPedestrianFilter, ParticleData::CParticleList> {
 public:
  explicit MrptPedestrianFilter(std::size_t n) {
    m_particles.resize(n);
    auto& rng = mrpt::random::getRandomGenerator();
    for (auto& p : m_particles) {
      const double r = std::sqrt(rng.drawUniform(0, 1));
      const double a = rng.drawUniform(0, 2 * M_PI);
      p.d.x = 1 + r * std::cos(a);
      p.d.y = 1 + r * std::sin(a);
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
    auto& rng = mrpt::random::getRandomGenerator();
    const double k = -0.5 / (fix_sigma * fix_sigma);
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
};

}  // namespace

bool have_mrpt() { return true; }

std::optional<double> mrpt_ns_per_particle(std::size_t particles, std::size_t steps, int repetitions) {
  std::vector<double> runs;
  for (int rep = 0; rep < repetitions; ++rep) {
    mrpt::random::getRandomGenerator().randomize(9);
    MrptPedestrianFilter filter(particles);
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

}  // namespace indoorfuse::host
