// libFuzzer: the scenario reader (`simulate --scenario`), and a short simulation of what it
// accepts: the log it would write must hold only finite numbers, or be refused as overflowing.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/sim/simulator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace indoorfuse;
  // The reader takes a path (scenario names are looked up in a folder): one file per process.
  static const std::string path = "/tmp/indoorfuse_fuzz_scenario_" + std::to_string(::getpid()) + ".json";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  try {
    host::sim::Scenario sc = host::sim::load_scenario(path, "/nonexistent");
    // Simulate only what is quick: a walk of at most 40 m, a sweep of at most 2,000 readings.
    double length = 0;
    for (std::size_t k = 1; k < sc.path.size(); ++k) {
      length += std::hypot(sc.path[k].x_m - sc.path[k - 1].x_m, sc.path[k].y_m - sc.path[k - 1].y_m);
    }
    double pause = 0;
    for (const auto& p : sc.path) pause += p.pause_s;
    const bool quick = sc.kind == "walk" ? length * sc.loops <= 40 && pause * sc.loops <= 120
                                         : static_cast<double>(sc.sweep_readings) * static_cast<double>(sc.sweep_distances_m.size()) *
                                                   static_cast<double>(sc.site.beacons.size()) <= 2000;
    if (quick && sc.imu.accel_rate_hz <= 500 && sc.imu.gyro_rate_hz <= 500 && sc.imu.quat_rate_hz <= 500) {
      const host::sim::SimulationOutput out = host::sim::simulate(sc, 1);
      std::ostringstream log;
      host::write_event_log(log, out.events);
      (void)host::site_to_json(out.engine_site);
    }
  } catch (const host::InputError&) {
  } catch (const host::NonFiniteOutput&) {
    // refused as `simulate` refuses it: nothing written
  }
  return 0;
}
