// The fault-scenario suite (issue 14): a simulated walk replayed in `best` with one fault at a
// time, from 60 s to 75 s. Each case asserts that no estimate is non-finite, that no estimate
// claims `ok` outside the site's bounds, and that within 30 s of walking after the fault the
// error is back within twice the same walk's error without the fault (issue 14's bound; what
// each fault reaches is in docs/reliability.md, mostly within 15 % of the no-fault walk).
//
// The walk: fc132 (the shipped scenario, three beacons) at seed 2001, a scored seed no default was chosen
// on, cut to 150 s. The no-fault error is the mean over [105 s, 150 s]: the recovery window.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/host/eval/truth.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/sim/simulator.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

constexpr double kFaultStart = 60, kFaultEnd = 75, kRecovered = kFaultEnd + 30, kWalkEnd = 150;

struct Walk {
  EventLog log;
  Site site;
};

const Walk& walk() {
  static const Walk w = [] {
    const sim::Scenario sc = sim::load_scenario("fc132", std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios");
    sim::SimulationOutput out = sim::simulate(sc, 2001);
    Walk made;
    made.log.path = "fc132-seed2001";
    for (const LogEvent& e : out.events) {
      if (e.t_s <= kWalkEnd) made.log.events.push_back(e);
    }
    made.site = out.engine_site;
    return made;
  }();
  return w;
}

bool in_fault(const LogEvent& e) { return e.t_s >= kFaultStart && e.t_s < kFaultEnd; }
bool is_imu(const LogEvent& e) {
  return e.type == EventType::kAccel || e.type == EventType::kGyro || e.type == EventType::kQuat;
}

struct Outcome {
  std::vector<TrackPoint> track;
  double recovery_error_m = 0;  ///< Mean error over the recovery window (shifted by `shift`).
  std::size_t scored = 0;
};

Outcome run(const EventLog& log, double shift_s = 0) {
  ReplayOptions ro;
  ro.seed = 1;
  Outcome o;
  o.track = replay(log, walk().site, fusion::LocalizerConfig::preset(fusion::Mode::kBest), ro).track;
  const TruthTrack truth = TruthTrack::of(log);
  double sum = 0;
  for (const TrackPoint& p : o.track) {
    if (!is_position_estimate(p.status) || p.t_s < kRecovered + shift_s || p.t_s > kWalkEnd + shift_s) continue;
    double x = 0, y = 0;
    if (!truth.at(p.t_s, &x, &y)) continue;
    sum += std::hypot(p.x_m - x, p.y_m - y);
    ++o.scored;
  }
  o.recovery_error_m = o.scored ? sum / static_cast<double>(o.scored) : INFINITY;
  return o;
}

const Outcome& baseline() {
  static const Outcome b = run(walk().log);
  return b;
}

/// The checks every fault must pass.
void expect_fault_proof(const std::string& fault, const EventLog& faulty, double shift_s = 0) {
  const Outcome o = run(faulty, shift_s);
  const SiteBounds& b = *walk().site.bounds;
  ASSERT_FALSE(o.track.empty()) << fault;
  std::size_t ok_outside = 0, non_finite = 0;
  for (const TrackPoint& p : o.track) {
    for (double v : {p.t_s, p.x_m, p.y_m, p.cov_xx, p.cov_xy, p.cov_yy}) non_finite += std::isfinite(v) ? 0 : 1;
    const bool inside = p.x_m >= b.min_x_m && p.x_m <= b.max_x_m && p.y_m >= b.min_y_m && p.y_m <= b.max_y_m;
    ok_outside += p.status == Status::kOk && !inside ? 1 : 0;
  }
  EXPECT_EQ(non_finite, 0u) << fault;
  EXPECT_EQ(ok_outside, 0u) << fault << ": estimates with status ok outside the site";
  ASSERT_GT(o.scored, 20u) << fault << ": too few estimates after the fault";
  EXPECT_LE(o.recovery_error_m, 2 * baseline().recovery_error_m)
      << fault << ": " << o.recovery_error_m << " m 30 s after the fault, " << baseline().recovery_error_m
      << " m without it";
  // The figures of docs/reliability.md's fault table.
  std::printf("fault-suite: %-20s recovery-window mean error %.3f m (no fault %.3f m), %zu estimates\n", fault.c_str(),
              o.recovery_error_m, baseline().recovery_error_m, o.scored);
}

EventLog with(const std::function<void(std::vector<LogEvent>*)>& fault) {
  EventLog log = walk().log;
  fault(&log.events);
  return log;
}

void erase_if(std::vector<LogEvent>* events, const std::function<bool(const LogEvent&)>& drop) {
  events->erase(std::remove_if(events->begin(), events->end(), drop), events->end());
}

TEST(FaultSuite, TheWalkWithoutAFaultIsTheYardstick) {
  // The yardstick must itself be a working track, or "twice it" would prove nothing (the walk
  // scores 0.83 m here; the bound is within 25 % of that).
  EXPECT_GT(baseline().scored, 50u);
  EXPECT_LT(baseline().recovery_error_m, 1.03);
}

TEST(FaultSuite, OneBeaconSilent) {
  expect_fault_proof("beacon silent", with([](std::vector<LogEvent>* ev) {
    erase_if(ev, [](const LogEvent& e) { return in_fault(e) && e.type == EventType::kAdvert && e.beacon_id == "node1"; });
  }));
}

TEST(FaultSuite, AllBeaconsSilent) {
  expect_fault_proof("all silent", with([](std::vector<LogEvent>* ev) {
    erase_if(ev, [](const LogEvent& e) { return in_fault(e) && e.type == EventType::kAdvert; });
  }));
}

TEST(FaultSuite, ImuStops) {
  expect_fault_proof("IMU stops", with([](std::vector<LogEvent>* ev) {
    erase_if(ev, [](const LogEvent& e) { return in_fault(e) && is_imu(e); });
  }));
}

TEST(FaultSuite, ImuSaturates) {
  // The accelerometer rails at 1.2 g on every axis (a sensor set to a range too small).
  expect_fault_proof("IMU saturation", with([](std::vector<LogEvent>* ev) {
    for (LogEvent& e : *ev) {
      if (!in_fault(e) || e.type != EventType::kAccel) continue;
      for (int k = 0; k < 3; ++k) e.v[k] = std::clamp(e.v[k], -11.8, 11.8);
    }
  }));
}

TEST(FaultSuite, ASingleSpike) {
  // One accelerometer sample of 150 m/s^2 (within the 16 g full scale, so not refused as
  // impossible: a knock on the device).
  expect_fault_proof("single spike", with([](std::vector<LogEvent>* ev) {
    for (LogEvent& e : *ev) {
      if (e.type == EventType::kAccel && e.t_s >= kFaultStart) {
        e.v[2] = 150;
        break;
      }
    }
  }));
}

TEST(FaultSuite, AClockJumpForwards) {
  // From the fault's start on, every event is an hour later (a device that slept).
  const EventLog jumped = with([](std::vector<LogEvent>* ev) {
    for (LogEvent& e : *ev) {
      if (e.t_s >= kFaultStart) e.t_s += 3600;
    }
  });
  expect_fault_proof("clock jump forwards", jumped, 3600);
}

TEST(FaultSuite, RssiOutliers) {
  // A third of the adverts 25 dB off, either way (reflections, a body against the antenna).
  expect_fault_proof("RSSI outliers", with([](std::vector<LogEvent>* ev) {
    Rng rng(3);
    for (LogEvent& e : *ev) {
      if (!in_fault(e) || e.type != EventType::kAdvert) continue;
      const double u = static_cast<double>(rng.uniform());
      if (u < 1.0 / 6) e.v[0] += 25;
      else if (u < 1.0 / 3) e.v[0] -= 25;
    }
  }));
}

TEST(FaultSuite, QuaternionGarbage) {
  // The orientation output is junk: components anywhere in [-5, 5], every other one scaled to
  // unit norm (so that the norm check alone cannot refuse it). The gyro carries the heading.
  expect_fault_proof("quaternion garbage", with([](std::vector<LogEvent>* ev) {
    Rng rng(4);
    bool unit = false;
    for (LogEvent& e : *ev) {
      if (!in_fault(e) || e.type != EventType::kQuat) continue;
      double n = 0;
      for (double& v : e.v) {
        v = 10 * static_cast<double>(rng.uniform()) - 5;
        n += v * v;
      }
      if ((unit = !unit)) {
        for (double& v : e.v) v /= std::sqrt(n);
      }
    }
  }));
}

TEST(FaultSuite, DuplicatedEvents) {
  // Every event in the window delivered twice (a buffer replayed by a driver).
  expect_fault_proof("duplicated events", with([](std::vector<LogEvent>* ev) {
    std::vector<LogEvent> out;
    out.reserve(ev->size() * 2);
    for (const LogEvent& e : *ev) {
      out.push_back(e);
      if (in_fault(e) && e.type != EventType::kTruthPos && e.type != EventType::kTruthStep) out.push_back(e);
    }
    *ev = std::move(out);
  }));
}

}  // namespace
}  // namespace indoorfuse::host
