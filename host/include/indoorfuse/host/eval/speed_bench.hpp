// The CLI's own speed benchmark (`indoorfuse bench speed`): the particle-filter step of the
// seed's loop (a step prediction, a fix update, resampling) timed on one core, for indoorfuse
// and, when the build found Debian's libmrpt-dev, for MRPT's CParticleFilter on the same model.
#pragma once

#include <cstddef>
#include <optional>

namespace indoorfuse::host {

struct SpeedReport {
  std::size_t particles = 0;
  std::size_t steps = 0;
  double pf_ns_per_particle = 0;       ///< Median over repetitions.
  std::size_t pf_bytes_per_particle = 0;
  std::size_t localizer_bytes = 0;     ///< sizeof(LocalizerWithStorage<5000>).
  std::optional<double> mrpt_ns_per_particle;  ///< MRPT as shipped: double, exact Gaussians, libm.
  /// MRPT's framework with indoorfuse's numerics (float, quantised noise, tabulated rotation).
  std::optional<double> mrpt_same_numerics_ns_per_particle;
};

/// Runs `repetitions` timed runs of `steps` PF steps at `particles` particles.
SpeedReport run_speed_bench(std::size_t particles, std::size_t steps, int repetitions);

/// Whether this build has the MRPT comparison.
bool have_mrpt();

/// MRPT's CParticleFilter on the same model, with its own numerics; nullopt without MRPT.
std::optional<double> mrpt_ns_per_particle(std::size_t particles, std::size_t steps, int repetitions);

/// MRPT's CParticleFilter on the same model with indoorfuse's numerics; nullopt without MRPT.
std::optional<double> mrpt_same_numerics_ns_per_particle(std::size_t particles, std::size_t steps, int repetitions);

}  // namespace indoorfuse::host
