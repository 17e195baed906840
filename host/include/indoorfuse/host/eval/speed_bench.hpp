// The CLI's own speed benchmark (`indoorfuse bench speed`): the particle-filter step of the
// seed's loop (a step prediction, a fix update, resampling) timed on one core, for indoorfuse
// and, when the build found Debian's libmrpt-dev, for MRPT's CParticleFilter on the same model.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace indoorfuse::host {

struct SpeedReport {
  std::size_t particles = 0;
  std::size_t steps = 0;
  double pf_ns_per_particle = 0;       ///< Median over repetitions.
  /// `best`'s tight step (predict with bias and scale states, RSSI likelihood on 3 beacons).
  double best_ns_per_particle = 0;
  /// What each beacon heard adds to it (11 beacons against 3, over 8).
  double best_ns_per_particle_per_beacon = 0;
  std::size_t pf_bytes_per_particle = 0;
  std::size_t localizer_bytes = 0;     ///< sizeof(LocalizerWithStorage<5000>).
  std::optional<double> mrpt_ns_per_particle;  ///< MRPT as shipped: double, exact Gaussians, libm.
  /// MRPT's framework with indoorfuse's numerics (float, quantised noise, tabulated rotation).
  std::optional<double> mrpt_same_numerics_ns_per_particle;
};

/// End to end: a simulated fc132 walk written as an event log and replayed from the file
/// (scan_event_log + replay_file: reading, parsing and the engine), as `run` does.
struct ReplaySpeedReport {
  double log_duration_s = 0;
  double best_x_realtime = 0;     ///< Log duration / wall time, median of the repetitions.
  double seed_pf_x_realtime = 0;
  /// Peak resident memory of `indoorfuse run --mode best` (a child process) on the same walk
  /// lasting `long_minutes`; nullopt when the child could not be run or did not say.
  std::optional<double> long_peak_rss_mib;
  double long_log_mib = 0;  ///< Size of that log file.
  double long_minutes = 0;
};

/// `cli` is the indoorfuse binary for the long child run (empty or long_minutes <= 0: skipped).
ReplaySpeedReport run_replay_bench(const std::string& scenario_dir, std::uint64_t seed, int repetitions,
                                   const std::string& cli, double long_minutes);

/// Runs `repetitions` timed runs of `steps` PF steps at `particles` particles.
SpeedReport run_speed_bench(std::size_t particles, std::size_t steps, int repetitions);

/// Whether this build has the MRPT comparison.
bool have_mrpt();

/// MRPT's CParticleFilter on the same model, with its own numerics; nullopt without MRPT.
std::optional<double> mrpt_ns_per_particle(std::size_t particles, std::size_t steps, int repetitions);

/// MRPT's CParticleFilter on the same model with indoorfuse's numerics; nullopt without MRPT.
std::optional<double> mrpt_same_numerics_ns_per_particle(std::size_t particles, std::size_t steps, int repetitions);

}  // namespace indoorfuse::host
