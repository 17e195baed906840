// Cortex-M4F test image, run under qemu-system-arm -M mps2-an386 with semihosting:
//  1. the core's host-independent checks (exact trilateration, EWMA step response, Butterworth
//     DC gain, quaternion algebra, Kalman two-step, particle weights), each printed;
//  2. the budgets: stack high-water mark, sizeof the 5000-particle engine, and the instruction
//     count of a particle-filter step at N = 5000 (QEMU -icount shift=0 makes one instruction
//     one nanosecond of virtual time; SysTick counts the 25 MHz core clock, so 40 instructions a
//     tick);
//  3. the embedded event log replayed through the full engine (best mode, 5000 particles),
//     compared with the host's track for the same log.
// The exit status is the number of failed checks (0: pass). Results are printed as
// `device-report {json}` for `make device-report`.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>

#include "embedded_log.hpp"
#include "indoorfuse/fusion/kalman_filter.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/fusion/site_image.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/imu/butterworth.hpp"
#include "indoorfuse/imu/sos_filter.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

using namespace indoorfuse;

namespace {

int g_failed = 0;
int g_passed = 0;

void check(bool ok, const char* what, int line) {
  if (ok) {
    ++g_passed;
  } else {
    ++g_failed;
    std::printf("FAIL %s (device_main.cpp:%d)\n", what, line);
  }
}
#define CHECK(cond) check((cond), #cond, __LINE__)

// --- SysTick (ARMv7-M system control space) ---
volatile std::uint32_t* const kSystCsr = reinterpret_cast<volatile std::uint32_t*>(0xE000E010);
volatile std::uint32_t* const kSystRvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E014);
volatile std::uint32_t* const kSystCvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E018);

void systick_start() {
  *kSystRvr = 0x00FFFFFF;
  *kSystCvr = 0;
  *kSystCsr = 0x5;  // enable, core clock, no interrupt
}
std::uint32_t systick_now() { return *kSystCvr; }  // counts down

// Static storage for the engine, constructed in place once the config is known (no heap).
using Engine = fusion::LocalizerWithStorage<5000>;
alignas(Engine) unsigned char g_engine_memory[sizeof(Engine)];
fusion::ParticleStorage<5000> g_particles;

void unit_checks() {
  // Exact ranges return the true position (seed eq. 11-14 generalised).
  const Vec2 anchors[4] = {{0, 0}, {Real(3.5), 0}, {Real(1.75), Real(4.6)}, {0, Real(4.6)}};
  const Vec2 truth{Real(1.1), Real(2.9)};
  trilateration::RangeObservation obs[4];
  for (int i = 0; i < 4; ++i) obs[i] = {anchors[i], (truth - anchors[i]).norm(), 0};
  trilateration::TrilaterationConfig tc;
  trilateration::TrilaterationResult res;
  CHECK(trilaterate(tc, Span<const trilateration::RangeObservation>(obs, 4), &res) == Status::kOk);
  CHECK(std::fabs(res.position_m.x - truth.x) < 1e-3f &&
        std::fabs(res.position_m.y - truth.y) < 1e-3f);
  const trilateration::RangeObservation collinear[3] = {
      {{0, 0}, 1, 0}, {{1, 0}, 1, 0}, {{2, 0}, 1, 0}};
  CHECK(trilaterate(tc, Span<const trilateration::RangeObservation>(collinear, 3), &res) ==
        Status::kIllConditioned);

  // EWMA step response (seed eq. 2): the gap closes by (1 - eta)^k.
  rssi::RssiSmoother smoother;
  CHECK(smoother.update(0, -70, Timestamp::from_us(0)) == Status::kOk);
  for (int k = 1; k <= 5; ++k)
    CHECK(smoother.update(0, -60, Timestamp::from_us(k * 100000)) == Status::kOk);
  rssi::SmoothedRssi s;
  CHECK(smoother.smoothed(0, Timestamp::from_us(500000), &s) == Status::kOk);
  CHECK(std::fabs(s.rssi_dbm - (-60.0f - 10.0f * std::pow(0.8f, 5.0f))) < 1e-4f);

  // Butterworth 4th order 3 Hz at 128 Hz: unit DC gain in float, -3 dB at the cutoff.
  imu::ButterworthConfig bc;
  bc.prewarp = true;
  imu::ButterworthDesign d;
  CHECK(imu::design_butterworth_lowpass(bc, &d) == Status::kOk);
  CHECK(std::fabs(d.a[1] - (-3.615352702016)) < 1e-9);
  imu::SosFilter f(d);
  Real y = 0;
  for (int i = 0; i < 3000; ++i) y = f.process(1);
  CHECK(std::fabs(y - 1) < 2e-5f);
  CHECK(std::fabs(imu::magnitude_response(d, 3, 128) - 0.7071067811865476) < 1e-9);

  // Quaternions: ij = k, a 90 degree yaw maps x to y.
  const Quaternion k = Quaternion{0, 1, 0, 0} * Quaternion{0, 0, 1, 0};
  CHECK(k.w == 0 && k.z == 1);
  const Vec3 v = Quaternion::from_yaw(kPi / 2).rotate({1, 0, 0});
  CHECK(std::fabs(v.y - 1) < 1e-6f);

  // Kalman filter, one step and one fix with the seed's tuning.
  fusion::KalmanFilter kf;
  kf.reset({0, 0});
  CHECK(kf.predict({Real(0.7), 0}) == Status::kOk);
  CHECK(kf.update({2, 1}) == Status::kOk);
  CHECK(std::fabs(kf.state_m().x - (0.7f + 0.02f / 200.02f * 1.3f)) < 1e-6f);

  // Particle weights sum to one after an update.
  fusion::ParticleFilterConfig pc;
  pc.particles = 1000;
  fusion::ParticleFilter pf(pc, g_particles.buffers());
  CHECK(pf.reset({1, 1}, 1) == Status::kOk);
  CHECK(pf.predict_step(Real(0.7), 0) == Status::kOk);
  CHECK(pf.update_fix({Real(1.5), 1}, 1) == Status::kOk);
  Real sum = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) sum += pf.weight(i);
  CHECK(std::fabs(sum - 1) < 1e-4f);
}

/// Instructions per particle of a PF step at N = 5000 on a gentle curve: `steps` steps of
/// 0.7 m, each a prediction then `update(pf, truth)`, the first two as warm-up (SysTick counts
/// down, 24 bits, one tick = 40 instructions under -icount shift=0).
/// `bias_shift_rad` moves the whole heading-bias cloud after the reset (and the PDR heading the
/// other way, so the walk is the same): the cost of a filter whose bias has drifted.
template <class Update>
double instructions_per_particle(fusion::ParticleFilterConfig pc, int steps, Update update,
                                 Real bias_shift_rad = 0) {
  pc.particles = 5000;
  fusion::ParticleFilter pf(pc, g_particles.buffers());
  (void)pf.reset({1, 1});
  for (std::size_t i = 0; i < 5000; ++i) g_particles.heading_bias_rad[i] += bias_shift_rad;
  Vec2 truth{1, 1};
  Real heading = 0;
  std::uint32_t ticks = 0;
  for (int k = 0; k < steps; ++k) {
    heading += Real(0.05);
    truth += Vec2{std::cos(heading), std::sin(heading)} * Real(0.7);
    const std::uint32_t t0 = systick_now();
    (void)pf.predict_step(Real(0.7), heading - bias_shift_rad);
    update(pf, truth);
    const std::uint32_t t1 = systick_now();
    if (k >= 2) ticks += (t0 - t1) & 0x00FFFFFF;
  }
  return static_cast<double>(ticks) * 40.0 / (steps - 2) / 5000.0;
}

/// The seed preset: predict, fix weight and systematic resampling after every update.
double pf_instructions_per_particle() {
  return instructions_per_particle(
      fusion::ParticleFilterConfig::seed_preset(), 6,
      [](fusion::ParticleFilter& pf, Vec2 truth) { (void)pf.update_fix(truth, Real(2)); });
}

/// `best`'s filter: predict with heading-bias and step-scale states and diffusion, then the
/// tight likelihood on three beacons' RSSI (ESS resampling when due, averaged over the steps);
/// with the bias cloud centred on 0 or drifted by `bias_shift_rad`.
double pf_best_instructions_per_particle(Real bias_shift_rad = 0) {
  const ranging::PathLossModel model{-59, Real(1.6), 4};
  return instructions_per_particle(
      fusion::LocalizerConfig::preset(fusion::Mode::kBest).pf.filter, 10,
      [&](fusion::ParticleFilter& pf, Vec2 truth) {
        const Vec2 anchors[3] = {{0, 0}, {Real(3.5), 0}, {Real(1.75), Real(4.6)}};
        fusion::BeaconRssi heard[3];
        for (int b = 0; b < 3; ++b) {
          heard[b] = {anchors[b], model.rssi_at_dbm((truth - anchors[b]).norm() + Real(0.3)), model,
                      0};
        }
        (void)pf.update_rssi(Span<const fusion::BeaconRssi>(heard, 3));
      },
      bias_shift_rad);
}

/// The compact constant form of an event (kind, four floats) as the engine's typed event.
fusion::Event to_event(const device::EmbeddedEvent& ev) {
  const Timestamp t = Timestamp::from_us(ev.t_us);
  switch (ev.kind) {
    case 0: return fusion::Event::accel(t, {ev.v[0], ev.v[1], ev.v[2]});
    case 1: return fusion::Event::gyro(t, {ev.v[0], ev.v[1], ev.v[2]});
    case 2: return fusion::Event::orientation(t, {ev.v[0], ev.v[1], ev.v[2], ev.v[3]});
    case 3: return fusion::Event::advert(t, static_cast<std::uint32_t>(ev.v[0]), ev.v[1]);
    default: return fusion::Event::scan_end(t);
  }
}

/// The site image as the receiver reads it from its card: encoded and decoded on the device
/// (little-endian bytes, binary32 bits and the config entries on this FPU and ABI).
void site_image_check() {
  static fusion::SiteImageBeacon beacons[3];
  static std::uint8_t bytes[fusion::site_image_size(3, 160, 0, false, true)];
  for (int i = 0; i < 3; ++i) {
    beacons[i].id[0] = static_cast<char>('a' + i);
    beacons[i].info = {{Real(1.5) * static_cast<Real>(i), Real(2)}, {Real(-60), Real(1.9), Real(4)}, Real(2.2)};
  }
  beacons[1].info.position_sigma_m = Real(6);  // placed from a floor plan: a version 4 image
  fusion::SiteImageHeader h;
  h.beacons = 3;
  h.config = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  h.config.pf.filter.particles = 1234;
  h.config.inertial.steps.detector.weinberg_kappa = Real(0.47);
  std::size_t n = 0;
  CHECK(fusion::site_image_config_entries() <= 160);
  CHECK(fusion::encode_site_image(h, beacons, bytes, sizeof bytes, &n) == Status::kOk);
  static fusion::SiteImageBeacon back[3];
  fusion::SiteImageHeader got;
  CHECK(fusion::decode_site_image(bytes, n, &got, back, 3) == Status::kOk);
  CHECK(got.config.pf.filter.particles == 1234 && got.config.inertial.steps.detector.weinberg_kappa == Real(0.47));
  CHECK(got.config.mode == fusion::Mode::kBest && got.unknown_entries == 0);
  CHECK(back[2].info.position_m.x == Real(3) && back[1].id[0] == 'b' && back[0].info.height_m == Real(2.2));
  CHECK(bytes[4] == fusion::kSiteImageVersionPriors && back[1].info.position_sigma_m == Real(6) &&
        back[0].info.position_sigma_m < 0);
  bytes[n / 2] ^= 0x10;
  CHECK(fusion::decode_site_image(bytes, n, &got, back, 3) != Status::kOk);
  // With a radio map (version 5): the grid, the values and the beacons' fields come back, and
  // the decoded map answers as the encoded one.
  static const Real nodes[2 * 2 * 3] = {-50, -52, -54, -51, -53, -55, -60, -61, -62, -63, -64, -65};
  fusion::RadioMap map;
  map.origin_m = {0, 0};
  map.cell_m = 1;
  map.cols = 3;
  map.rows = 2;
  map.fields = 2;
  map.mean_dbm = Span<const Real>(nodes, 12);
  beacons[0].info.map_field = 1;
  beacons[0].info.map_sigma_db = Real(3.5);
  static std::uint8_t mapped[fusion::site_image_size(3, 160, 0, false, true, 12)];
  CHECK(fusion::encode_site_image(h, beacons, mapped, sizeof mapped, &n, nullptr, &map) == Status::kOk);
  static Real values[12];
  fusion::RadioMap back_map;
  CHECK(fusion::decode_site_image(mapped, n, &got, back, 3, nullptr, 0, &back_map, values, 12) == Status::kOk);
  CHECK(mapped[4] == fusion::kSiteImageVersionRadioMap && got.has_radio_map && back_map.fields == 2);
  CHECK(back[0].info.map_field == 1 && back[0].info.map_sigma_db == Real(3.5) && back[1].info.map_field == -1);
  CHECK(back_map.expected_dbm(1, {Real(1.5), Real(0.5)}) == map.expected_dbm(1, {Real(1.5), Real(0.5)}));
}

fusion::WallStorage<4, 64, 64, 1024> g_wall_storage;

/// Walls on the device: a site image with a wall and its door, decoded into fixed arrays, the
/// index and the clearance grid built in static storage (no heap), and a particle filter whose
/// cloud walks east through the door: every particle east of the wall after resampling came
/// through the door's rows.
void walls_check() {
  static const fusion::WallSegment walls[2] = {{{5, 0}, {5, Real(2.5)}}, {{5, Real(3.5)}, {5, 6}}};
  static std::uint8_t bytes[fusion::site_image_size(0, 160, 2)];
  fusion::SiteImageHeader h;
  h.walls = 2;
  h.config = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  std::size_t n = 0;
  CHECK(fusion::encode_site_image(h, nullptr, bytes, sizeof bytes, &n, walls) == Status::kOk);
  // The receiver's fixed capacity (WallStorage, as the ESP32 boot path has it: g_wall_storage,
  // at namespace scope): a site of 6 x 2 m holds few cells.
  fusion::WallStorage<4, 64, 64, 1024>& stored = g_wall_storage;
  fusion::SiteImageHeader back;
  CHECK(fusion::decode_site_image(bytes, n, &back, nullptr, 0, stored.walls, 4) == Status::kOk && back.walls == 2);
  CHECK(stored.build(back.walls) == Status::kOk && stored.has_clearance);
  const fusion::WallMap& map = stored.map;
  CHECK(map.crosses({4, 1}, {6, 1}) && !map.crosses({4, 3}, {6, 3}));
  static fusion::ParticleStorage<512> storage;
  fusion::ParticleFilterConfig pc;
  pc.particles = 512;
  pc.step_length_sigma_m = Real(0.05);
  pc.heading_sigma_rad = Real(0.05);
  fusion::ParticleFilter pf(pc, storage.buffers());
  pf.set_walls(&map);
  CHECK(pf.reset({3, 3}, Real(0.8)) == Status::kOk);
  for (int k = 0; k < 8; ++k) CHECK(pf.predict_step(Real(0.6), 0) == Status::kOk);
  CHECK(pf.resample_now() == Status::kOk);
  std::size_t east = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) {
    if (storage.x_m[i] <= 5) continue;
    ++east;
    CHECK(storage.y_m[i] > Real(2.3) && storage.y_m[i] < Real(3.7));
  }
  CHECK(east > 400 && pf.diagnostics().wall_crossings > 20);
}

/// A radio map from constant data on the device: a reading with a field is weighed against the
/// map's bilinear value (the scalar core's block loop), the others against their model.
void radio_map_check() {
  // One field, a plane -60 - 2x - 3y on 5 x 5 nodes 1 m apart from (0, 0).
  static Real nodes[25];
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) nodes[r * 5 + c] = Real(-60) - Real(2 * c) - Real(3 * r);
  }
  fusion::RadioMap map;
  map.cell_m = 1;
  map.cols = map.rows = 5;
  map.fields = 1;
  map.mean_dbm = Span<const Real>(nodes, 25);
  static fusion::ParticleStorage<16> storage;
  fusion::ParticleFilterConfig pc;
  pc.particles = 16;
  pc.resample = fusion::ResamplePolicy::kEssBelow;
  pc.ess_threshold = Real(1e-6);
  pc.rssi_outlier_cap_sigma = 0;
  fusion::ParticleFilter pf(pc, storage.buffers());
  CHECK(pf.set_radio_map(&map) == Status::kOk);
  CHECK(pf.reset({0, 0}, 0) == Status::kOk);
  for (std::size_t i = 0; i < 16; ++i) {
    storage.x_m[i] = Real(0.25) * static_cast<Real>(i % 4) + Real(1);
    storage.y_m[i] = Real(0.5) * static_cast<Real>(i / 4) + Real(1);
  }
  const fusion::BeaconRssi heard[1] = {{{0, 0}, Real(-70), {-50, 2, 2}, 0}};
  const std::int16_t fields[1] = {0};
  CHECK(pf.update_rssi(Span<const fusion::BeaconRssi>(heard, 1), nullptr, nullptr, fields) == Status::kOk);
  for (std::size_t i = 1; i < 16; ++i) {
    const Real r0 = Real(-70) - (Real(-60) - 2 * storage.x_m[0] - 3 * storage.y_m[0]);
    const Real ri = Real(-70) - (Real(-60) - 2 * storage.x_m[i] - 3 * storage.y_m[i]);
    const Real expected = (r0 * r0 - ri * ri) / Real(8);  // -1/2 (r / 2 dB)^2, differenced
    CHECK(std::fabs(storage.log_weight[i] - storage.log_weight[0] - expected) < Real(1e-3) * (1 + std::fabs(expected)));
  }
}

/// The embedded site's table (its size is only known at link time: a fixed capacity here).
constexpr std::size_t kSiteCapacity = 16;
fusion::BeaconInfo g_site_beacons[kSiteCapacity];

bool embedded_site(fusion::SiteInfo* site) {
  if (device::kBeaconCount > kSiteCapacity) return false;
  for (std::size_t i = 0; i < device::kBeaconCount; ++i) {
    const device::EmbeddedBeacon& b = device::kBeacons[i];
    g_site_beacons[i] = {{b.x_m, b.y_m}, {b.rssi_at_1m_dbm, b.path_loss_exponent, 0}};
  }
  site->beacons = Span<const fusion::BeaconInfo>(g_site_beacons, device::kBeaconCount);
  site->has_bounds = true;
  site->bounds_min_m = {device::kBounds[0], device::kBounds[1]};
  site->bounds_max_m = {device::kBounds[2], device::kBounds[3]};
  return true;
}

fusion::LocalizerConfig embedded_config(fusion::Mode mode) {
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(mode);
  cfg.inertial.steps.filter.rate_hz = device::kAccelRateHz;
  cfg.start_m = {device::kStartX, device::kStartY};
  cfg.inertial.frame.initial_heading_rad = device::kStartHeading;
  cfg.pf.filter.seed = 1;
  cfg.pf.filter.particles = 5000;
  return cfg;
}

/// Instructions the engine spends per second of the embedded walk in `mode` (5000 particles
/// in the particle modes), every event's on_event timed: the input of the power budget
/// (docs/embedded.md).
double engine_instructions_per_second(fusion::Mode mode) {
  fusion::SiteInfo site;
  if (!embedded_site(&site)) return 0;
  Engine* engine = new (g_engine_memory) Engine(embedded_config(mode), site);
  fusion::Localizer& e = engine->engine();
  std::uint64_t ticks = 0;
  for (std::size_t i = 0; i < device::kEventCount; ++i) {
    const fusion::Event ev = to_event(device::kEvents[i]);
    const std::uint32_t t0 = systick_now();
    (void)e.on_event(ev);
    const std::uint32_t t1 = systick_now();
    ticks += (t0 - t1) & 0x00FFFFFF;
  }
  engine->~Engine();
  const double walk_s = static_cast<double>(device::kEvents[device::kEventCount - 1].t_us - device::kEvents[0].t_us) * 1e-6;
  return static_cast<double>(ticks) * 40.0 / walk_s;
}

/// Replays the embedded log; returns the largest distance from the host's track.
double replay_embedded(std::size_t* points) {
  fusion::SiteInfo site;
  if (!embedded_site(&site)) return 1e9;
  const fusion::LocalizerConfig cfg = embedded_config(fusion::Mode::kBest);
  Engine* engine = new (g_engine_memory) Engine(cfg, site);  // placement new: no heap
  fusion::Localizer& e = engine->engine();
  CHECK(e.init_status() == Status::kOk);
  double max_diff = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < device::kEventCount; ++i) {
    const Status st = e.on_event(to_event(device::kEvents[i]));
    if (st != Status::kOk || !e.updated()) continue;
    if (k < device::kHostTrackCount) {
      const double dx = static_cast<double>(e.estimate().x_m - device::kHostTrack[k].x_m);
      const double dy = static_cast<double>(e.estimate().y_m - device::kHostTrack[k].y_m);
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d > max_diff) max_diff = d;
    }
    ++k;
  }
  *points = k;
  CHECK(k == device::kHostTrackCount);
  return max_diff;
}

/// Stack high-water mark: paint 48 KiB below the current stack pointer, run, see how far the
/// paint was overwritten.
constexpr std::size_t kPaint = 48 * 1024;
std::uint8_t* paint_stack() {
  std::uint8_t* sp = static_cast<std::uint8_t*>(__builtin_frame_address(0));
  std::uint8_t* low = sp - kPaint;
  for (std::uint8_t* p = low; p < sp - 256; ++p) *p = 0xA5;
  return low;
}
std::size_t stack_used(const std::uint8_t* low) {
  const std::uint8_t* p = low;
  while (p < low + kPaint && *p == 0xA5) ++p;
  return kPaint - static_cast<std::size_t>(p - low);
}

}  // namespace

int main() {
  std::uint8_t* low = paint_stack();
  systick_start();
  unit_checks();
  site_image_check();
  walls_check();
  radio_map_check();
  const double insn = pf_instructions_per_particle();
  const double best_insn = pf_best_instructions_per_particle();
  const double best_drifted_insn = pf_best_instructions_per_particle(Real(0.8));
  std::size_t points = 0;
  const double diff = replay_embedded(&points);
  const double ips_best = engine_instructions_per_second(fusion::Mode::kBest);
  const double ips_seed_pf = engine_instructions_per_second(fusion::Mode::kSeedPf);
  const double ips_seed_kf = engine_instructions_per_second(fusion::Mode::kSeedKf);
  CHECK(ips_best > 0 && ips_seed_pf > 0 && ips_seed_kf > 0);
  // Tolerance 5 cm (docs/embedded.md): both FPUs are IEEE binary32, but picolibc's and glibc's
  // sinf/cosf/atan2f/powf/logf differ in the last bits and GCC may fuse multiply-adds (VFMA)
  // on the M4F; the particle filter's resampling can amplify such differences.
  CHECK(diff < 0.05);
  const std::size_t stack = stack_used(low);
  std::printf(
      "device-report {\"checks_passed\": %d, \"checks_failed\": %d, \"stack_bytes\": %u, "
      "\"localizer_bytes\": %u, \"pf_bytes_per_particle\": %u, \"pf_insn_per_particle\": %.1f, "
      "\"pf_step_insn\": %.0f, \"pf_step_ms_at_240mhz\": %.3f, \"host_track_points\": %u, "
      "\"host_track_max_diff_m\": %.6f, \"pf_best_insn_per_particle\": %.1f, "
      "\"pf_best_step_ms_at_240mhz\": %.3f, \"pf_best_drifted_insn_per_particle\": %.1f, "
      "\"engine_insn_per_s_best\": %.0f, "
      "\"engine_insn_per_s_seed_pf\": %.0f, \"engine_insn_per_s_seed_kf\": %.0f, \"walk_s\": %.3f, "
      "\"walk_accel_rate_hz\": %.1f}\n",
      g_passed, g_failed, static_cast<unsigned>(stack),
      static_cast<unsigned>(sizeof(fusion::LocalizerWithStorage<5000>)),
      static_cast<unsigned>(fusion::kParticleBytes), insn, insn * 5000, insn * 5000 / 240e6 * 1e3,
      static_cast<unsigned>(points), diff, best_insn, best_insn * 5000 / 240e6 * 1e3, best_drifted_insn, ips_best, ips_seed_pf, ips_seed_kf,
      static_cast<double>(device::kEvents[device::kEventCount - 1].t_us - device::kEvents[0].t_us) * 1e-6,
      static_cast<double>(device::kAccelRateHz));
  std::printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed;
}
