// Radio maps on the host: the site file's survey, and the map built from it.
#include "indoorfuse/host/eval/radio_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/sim/simulator.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

const ranging::PathLossModel kModel{-60, 2, 3};

/// A survey every `step` m over [0, 10] x [0, 8] of one beacon at (2, 4), each spot heard
/// `repeats` times: the model, 15 dB less behind the shelf x > 5, and Gaussian noise.
std::vector<TrainingReading> shadowed_survey(double step, int repeats, double noise_db,
                                             unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, noise_db);
  std::vector<TrainingReading> out;
  for (double x = 0; x <= 10 + 1e-9; x += step) {
    for (double y = 0; y <= 8 + 1e-9; y += step) {
      const double d = std::max(0.1, std::hypot(x - 2, y - 4));
      const double mean =
          static_cast<double>(kModel.rssi_at_dbm(static_cast<Real>(d))) - (x > 5 ? 15 : 0);
      for (int k = 0; k < repeats; ++k)
        out.push_back({x, y, 0, mean + (noise_db > 0 ? n(rng) : 0)});
    }
  }
  return out;
}

TEST(RadioMapBuild, AMapFromTheModelsOwnReadingsIsTheModel) {
  const std::vector<TrainingReading> readings = shadowed_survey(1, 1, 0, 1);
  std::vector<TrainingReading> clean;
  for (TrainingReading r : readings) {
    const double d = std::max(0.1, std::hypot(r.x_m - 2, r.y_m - 4));
    r.rssi_dbm = static_cast<double>(kModel.rssi_at_dbm(static_cast<Real>(d)));
    clean.push_back(r);
  }
  const BuiltRadioMap m = build_radio_map({{2, 4}}, {kModel}, clean, {0, 0}, {10, 8}, {});
  ASSERT_EQ(m.map.validate(), Status::kOk);
  EXPECT_EQ(m.map.fields, 1u);
  EXPECT_EQ(m.field_of_beacon[0], 0);
  EXPECT_DOUBLE_EQ(m.sigma_db[0], 1.0);  // no error left: the floor
  for (const Vec2 p : {Vec2{7, 1}, Vec2{0.5f, 7.5f}, Vec2{9, 4}}) {
    const double d = std::hypot(p.x - 2, p.y - 4);
    EXPECT_NEAR(m.map.expected_dbm(0, p), kModel.rssi_at_dbm(static_cast<Real>(d)), 0.35)
        << p.x << ", " << p.y;
  }
}

TEST(RadioMapBuild, TheSurveySeesTheShadowTheModelCannotAndCrossValidationFindsItsScale) {
  const std::vector<TrainingReading> readings = shadowed_survey(0.5, 3, 2, 7);
  const BuiltRadioMap m = build_radio_map({{2, 4}}, {std::nullopt}, readings, {0, 0}, {10, 8}, {});
  // Behind the shelf the map is the model less 15 dB; in front, the model (the fitted one is
  // pulled by the shadow: judge each side against the truth).
  auto truth = [](double x, double y) {
    return static_cast<double>(
               kModel.rssi_at_dbm(static_cast<Real>(std::max(0.1, std::hypot(x - 2, y - 4))))) -
           (x > 5 ? 15 : 0);
  };
  double worst = 0;
  for (double x = 0.25; x < 10; x += 0.5) {
    if (std::fabs(x - 5) < 1) continue;  // the edge itself is smoothed over a bandwidth
    for (double y = 0.25; y < 8; y += 0.5) {
      // Within a metre of the beacon the log curve bends faster than the nodes can follow.
      if (std::hypot(x - 2, y - 4) < 1) continue;
      const double e = std::fabs(
          m.map.expected_dbm(0, {static_cast<Real>(x), static_cast<Real>(y)}) - truth(x, y));
      worst = std::max(worst, e);
    }
  }
  EXPECT_LT(worst, 3.0);
  EXPECT_LE(m.bandwidth_m, 1.0);  // a sharp shadow: a short bandwidth
  // The readings' own noise (2 dB), and what held-out cells at the shelf's edge and at the
  // beacon miss.
  EXPECT_GT(m.sigma_db[0], 1.9);
  EXPECT_LT(m.sigma_db[0], 3.5);
  EXPECT_EQ(m.readings, readings.size());
}

TEST(RadioMapBuild, RefusesWhatItCannotBuild) {
  const std::vector<TrainingReading> readings = shadowed_survey(1, 1, 0, 1);
  EXPECT_THROW(build_radio_map({{2, 4}}, {kModel}, readings, {0, 0}, {0, 8}, {}),
               std::invalid_argument);
  std::vector<TrainingReading> stray = readings;
  stray[3].beacon = 4;
  EXPECT_THROW(build_radio_map({{2, 4}}, {kModel}, stray, {0, 0}, {10, 8}, {}),
               std::invalid_argument);
  const std::vector<TrainingReading> two(readings.begin(), readings.begin() + 2);
  EXPECT_THROW(build_radio_map({{2, 4}}, {kModel}, two, {0, 0}, {10, 8}, {}),
               std::invalid_argument);
  std::vector<TrainingReading> far = readings;
  far[0].x_m = 1e300;  // finite, but no bin holds it
  EXPECT_THROW(build_radio_map({{2, 4}}, {kModel}, far, {0, 0}, {10, 8}, {}),
               std::invalid_argument);
  RadioMapOptions tiny;
  tiny.cell_m = 1e-4;
  EXPECT_THROW(build_radio_map({{2, 4}}, {kModel}, readings, {0, 0}, {10, 8}, tiny),
               std::invalid_argument);
}

constexpr const char* kSite =
    R"({"beacons": [{"id": "a", "x_m": 2, "y_m": 4}, {"id": 7, "x_m": 9, "y_m": 1}],
  "bounds": {"min_x_m": 0, "min_y_m": 0, "max_x_m": 10, "max_y_m": 8},
  "radio_map": {"cell_m": 0.5, "bandwidth_m": 1.5, "points": [
    {"x_m": 1, "y_m": 1, "rssi": {"a": -68, "7": -80}},
    {"x_m": 3, "y_m": 1, "rssi": {"a": -66}},
    {"x_m": 5, "y_m": 6, "rssi": {"a": -71, "7": -77}},
    {"x_m": 8, "y_m": 2, "rssi": {"a": -79}}]}})";

TEST(RadioMapSite, TheSurveyRoundTripsAndTheEngineSiteMapsTheBeaconsItHeard) {
  const Site s = parse_site_text(kSite, "map.json");
  ASSERT_TRUE(s.radio_map);
  EXPECT_EQ(s.radio_map->points.size(), 4u);
  EXPECT_EQ(s.radio_map->points[0].rssi.size(), 2u);
  EXPECT_EQ(*s.radio_map->bandwidth_m, 1.5);
  const Site back = parse_site_text(site_to_json(s), "back.json");
  ASSERT_TRUE(back.radio_map);
  EXPECT_EQ(site_to_json(back), site_to_json(s));
  const EngineSite engine(s);
  ASSERT_NE(engine.radio_map(), nullptr);
  ASSERT_NE(engine.info().radio_map, nullptr);
  EXPECT_EQ(engine.info().beacons[0].map_field, 0);   // heard at four spots
  EXPECT_EQ(engine.info().beacons[1].map_field, -1);  // two: not mapped
  EXPECT_GE(engine.info().beacons[0].map_sigma_db, 1);
  // "use": false keeps the survey in the file and the engine on the model.
  Site off = s;
  off.radio_map->use = false;
  const EngineSite plain(off);
  EXPECT_EQ(plain.info().radio_map, nullptr);
  EXPECT_EQ(plain.info().beacons[0].map_field, -1);
}

TEST(RadioMapSite, ABadSurveyIsRefusedWithItsReason) {
  auto refused = [](const std::string& text, const std::string& fragment) {
    try {
      (void)parse_site_text(text, "bad.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  const std::string head = R"({"beacons": [{"id": "a", "x_m": 2, "y_m": 4}], )";
  const std::string box =
      R"("bounds": {"min_x_m": 0, "min_y_m": 0, "max_x_m": 10, "max_y_m": 8}, )";
  refused(head + R"("radio_map": {"points": [{"x_m": 1, "y_m": 1, "rssi": {"a": -60}}]}})",
          "needs the site's");
  refused(head + box + R"("radio_map": {"points": [{"x_m": 1, "y_m": 1, "rssi": {"b": -60}}]}})",
          "no beacon 'b'");
  refused(head + box + R"("radio_map": {"points": []}})", "non-empty");
  refused(head + box + R"("radio_map": {"cell": 1, "points": [{"x_m": 1, "y_m": 1, "rssi": {}}]}})",
          "unknown radio_map key");
  refused(head + box + R"("radio_map": {"points": [{"x_m": 1, "rssi": {"a": -60}}]}})", "y_m");
  refused(head + box + R"("radio_map": {"points": [{"x_m": 1, "y_m": 1, "rssi": {"a": "loud"}}]}})",
          "must be a number");
}

TEST(RadioMapSite, ASurveyFromALogPutsEachAdvertWhereTheTruthWasThen) {
  const Site site = parse_site_text(kSite, "map.json");
  EventLog log;
  log.events = {make_advert(0.5, "a", -70),  // before the truth: left out
                make_event(1, EventType::kTruthPos, 0, 0), make_advert(1.5, "a", -71),
                make_advert(1.75, "zz", -60),  // not a site beacon
                make_event(2, EventType::kTruthPos, 2, 4), make_advert(3, "7", -72),  // in a 4 s gap
                make_event(6, EventType::kTruthPos, 2, 4)};
  const SurveyFromLog s = survey_from_log(log, site);
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_DOUBLE_EQ(s.points[0].x_m, 1);
  EXPECT_DOUBLE_EQ(s.points[0].y_m, 2);
  ASSERT_EQ(s.points[0].rssi.size(), 1u);
  EXPECT_EQ(s.points[0].rssi[0].first, 0u);
  EXPECT_EQ(s.points[0].rssi[0].second, -71);
  EXPECT_EQ(s.unknown_beacon, 1u);
  EXPECT_EQ(s.without_truth, 2u);
  EXPECT_EQ(survey_from_log(log, site, 5).points.size(), 2u);  // the gap allowed
}

TEST(RadioMapSite, ASurveyOfTheRoomsMakesTheEngineBetterWhereWallsShadowTheBeacons) {
  // multi-room: two rooms, a 6 dB wall between them and an 8 dB corridor wall, which the
  // simulator's radio (not the engine's model) attenuates through. Four survey walks (their
  // adverts at their truth) make the map; five other walks are scored with and without it.
  const sim::Scenario sc =
      sim::load_scenario("multi-room", std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios");
  const Site site = sim::simulate(sc, 11).engine_site;
  SiteRadioMap map;
  for (std::uint64_t seed : {11, 15, 16, 17}) {
    EventLog walk;
    walk.events = sim::simulate(sc, seed).events;
    const SurveyFromLog got = survey_from_log(walk, site);
    EXPECT_EQ(got.unknown_beacon, 0u);
    map.points.insert(map.points.end(), got.points.begin(), got.points.end());
  }
  Site mapped = site;
  mapped.radio_map = map;
  double plain_sum = 0, mapped_sum = 0;
  for (std::uint64_t seed : {12, 13, 14, 18, 19}) {
    EventLog log;
    log.path = "multi-room";
    log.events = sim::simulate(sc, seed).events;
    // As `indoorfuse run --mode best` replays a log by default: from the first accepted fix.
    ReplayOptions ro;
    ro.seed = seed;
    ro.start_from_truth = false;
    fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
    cfg.start = fusion::StartPolicy::kFirstFix;
    plain_sum += score_track(replay(log, site, cfg, ro).track, log).stats.mean;
    mapped_sum += score_track(replay(log, mapped, cfg, ro).track, log).stats.mean;
  }
  EXPECT_LT(mapped_sum, 0.95 * plain_sum) << "mean error over five walks: " << plain_sum / 5
                                          << " m without, " << mapped_sum / 5 << " m with the map";
}

}  // namespace
}  // namespace indoorfuse::host
