#include <gtest/gtest.h>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "indoorfuse/fusion/config_visit.hpp"
#include "indoorfuse/host/import/floor_map.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/io/readers.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = indoorfuse::test::temp_dir() + "indoorfuse_" + name;
  std::ofstream(path) << text;
  return path;
}

/// Runs f, expects an InputError whose message contains every fragment.
template <typename F>
void expect_input_error(F f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    for (const auto& frag : fragments) {
      EXPECT_NE(std::string(e.what()).find(frag), std::string::npos)
          << "message '" << e.what() << "' lacks '" << frag << "'";
    }
  }
}

const char* kSite = R"({
  "beacons": [
    {"id": "b1", "x_m": 0, "y_m": 0},
    {"id": "b2", "x_m": 3.5, "y_m": 0, "z_m": 1.2},
    {"id": 7, "x_m": 1.75, "y_m": 4.6, "rssi_at_1m_dbm": -59, "path_loss_exponent": 1.6}
  ],
  "bounds": {"min_x_m": 0, "min_y_m": 0, "max_x_m": 3.5, "max_y_m": 4.6}
})";

TEST(Site, LoadsBeaconsAndBounds) {
  const Site site = load_site(write_temp("site.json", kSite));
  ASSERT_EQ(site.beacons.size(), 3u);
  EXPECT_EQ(site.beacons[2].id, "7");
  EXPECT_EQ(site.find("b2"), 1u);
  EXPECT_EQ(*site.beacons[1].z_m, 1.2);
  EXPECT_EQ(*site.beacons[2].path_loss_exponent, 1.6);
  ASSERT_TRUE(site.bounds.has_value());
  EXPECT_EQ(site.bounds->max_y_m, 4.6);
}

TEST(Site, APathLossCalibrationFilePlugsInByPath) {
  // The shape `indoorfuse calibrate pathloss --json` writes (extra keys are its own).
  write_temp("b1_pathloss.json",
             R"({"gamma": 1.8, "rssi_at_1m_dbm": -61.5, "shadowing_sigma_db": 3.2,
    "method": "joint", "n": 120})");
  const std::string site = write_temp("site_with_cal.json", R"({"beacons": [
    {"id": "b1", "x_m": 0, "y_m": 0, "calibration": "indoorfuse_b1_pathloss.json"},
    {"id": "b2", "x_m": 3, "y_m": 0, "rssi_at_1m_dbm": -59, "path_loss_exponent": 2}]})");
  const Site s = load_site(site);
  EXPECT_EQ(*s.beacons[0].path_loss_exponent, 1.8);
  EXPECT_EQ(*s.beacons[0].rssi_at_1m_dbm, -61.5);
  EXPECT_EQ(*s.beacons[0].shadowing_sigma_db, 3.2);
  EXPECT_EQ(*s.beacons[1].path_loss_exponent, 2);
  const std::string both = write_temp("site_cal_both.json", R"({"beacons": [
    {"id": "b1", "x_m": 0, "y_m": 0, "path_loss_exponent": 2, "calibration": "indoorfuse_b1_pathloss.json"}]})");
  expect_input_error([&] { load_site(both); }, {both + ":2:", "give one"});
  write_temp("not_pathloss.json", R"({"bias_rps": [0, 0, 0]})");
  const std::string wrong = write_temp("site_cal_wrong.json", R"({"beacons": [
    {"id": "b1", "x_m": 0, "y_m": 0, "calibration": "indoorfuse_not_pathloss.json"}]})");
  expect_input_error([&] { load_site(wrong); },
                     {"not_pathloss.json", "calibrate pathloss --json", "beacon 'b1'"});
}

TEST(Site, ABeaconsSurveyUncertaintyIsReadKeptAndHandedToTheEngine) {
  // "position_sigma_m" per beacon (docs/site-format.md): read, written back by save_site,
  // given to the engine's beacon table (-1 where a beacon declares none: the config's prior),
  // and refused when negative, with the beacon's line.
  const std::string path = write_temp("site_sigma.json", R"({"beacons": [
    {"id": "a", "x_m": 0, "y_m": 0, "position_sigma_m": 4.5},
    {"id": "b", "x_m": 3, "y_m": 0},
    {"id": "c", "x_m": 0, "y_m": 3, "position_sigma_m": 0}]})");
  const Site site = load_site(path);
  ASSERT_TRUE(site.beacons[0].position_sigma_m.has_value());
  EXPECT_EQ(*site.beacons[0].position_sigma_m, 4.5);
  EXPECT_FALSE(site.beacons[1].position_sigma_m.has_value());
  EXPECT_EQ(*site.beacons[2].position_sigma_m, 0);
  const std::string again = write_temp("site_sigma_again.json", "");
  save_site(again, site);
  const Site reread = load_site(again);
  EXPECT_EQ(*reread.beacons[0].position_sigma_m, 4.5);
  EXPECT_FALSE(reread.beacons[1].position_sigma_m.has_value());
  EXPECT_EQ(*reread.beacons[2].position_sigma_m, 0);
  const EngineSite engine(site);
  EXPECT_EQ(engine.info().beacons[0].position_sigma_m, Real(4.5));
  EXPECT_EQ(engine.info().beacons[1].position_sigma_m, Real(-1));
  EXPECT_EQ(engine.info().beacons[2].position_sigma_m, Real(0));
  const std::string negative = write_temp("site_sigma_negative.json", R"({"beacons": [
    {"id": "a", "x_m": 0, "y_m": 0},
    {"id": "b", "x_m": 3, "y_m": 0, "position_sigma_m": -2}]})");
  expect_input_error([&] { load_site(negative); },
                     {negative + ":3:", "beacon 'b'", "position_sigma_m must be >= 0"});
}

TEST(Site, RejectsMalformedFilesWithFileAndLine) {
  const std::string dup = write_temp("dup.json", R"({"beacons": [
    {"id": "a", "x_m": 0, "y_m": 0},
    {"id": "a", "x_m": 1, "y_m": 0}
  ]})");
  expect_input_error([&] { load_site(dup); }, {dup + ":3:", "duplicate beacon id 'a'"});
  const std::string bad_json = write_temp("bad.json", "{\"beacons\": [\n  {\"id\": \"a\",, }\n]}");
  expect_input_error([&] { load_site(bad_json); }, {bad_json + ":2:", "malformed JSON"});
  const std::string missing = write_temp("missing.json", R"({"beacons": [{"id": "a", "x_m": 0}]})");
  expect_input_error([&] { load_site(missing); }, {"missing number \"y_m\""});
  const std::string text_num =
      write_temp("textnum.json", R"({"beacons": [{"id": "a", "x_m": "zero", "y_m": 0}]})");
  expect_input_error([&] { load_site(text_num); }, {"\"x_m\" must be a number"});
  const std::string empty = write_temp("empty.json", "  \n");
  expect_input_error([&] { load_site(empty); }, {"empty file"});
  const std::string twice = write_temp(
      "twice_site.json", "{\"beacons\": [{\"id\": \"a\", \"x_m\": 0,\n \"x_m\": 5, \"y_m\": 0}]}");
  expect_input_error([&] { load_site(twice); }, {twice + ":2:", "\"x_m\" given twice"});
  // A misspelt calibration key would leave the beacon uncalibrated without a word: refused.
  const std::string typo = write_temp("typo_site.json", R"({"beacons": [
    {"id": "a", "x_m": 0, "y_m": 0, "rssi_at_1m_dbn": -60}]})");
  expect_input_error([&] { load_site(typo); },
                     {typo + ":2:", "beacon 'a'", "unknown key \"rssi_at_1m_dbn\""});
  const std::string top = write_temp(
      "top_site.json", "{\"beacons\": [{\"id\": \"a\", \"x_m\": 0, \"y_m\": 0}],\n \"bound\": {}}");
  expect_input_error([&] { load_site(top); }, {top + ":2:", "unknown key \"bound\""});
  expect_input_error([&] { load_site("/nonexistent/site.json"); }, {"cannot open file"});
}

TEST(Csv, PicksColumnsByNameAndReportsLines) {
  const std::string p = write_temp("cols.csv", "# comment\nrssi_dbm, distance_m\n-60,1\n\n-70,2\n");
  const auto samples = read_pathloss_csv(p);
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[1].distance_m, 2);
  EXPECT_EQ(samples[1].rssi_dbm, -70);

  const std::string nan = write_temp("nan.csv", "distance_m,rssi_dbm\n1,-60\n2,nan\n");
  expect_input_error([&] { read_pathloss_csv(nan); }, {nan + ":3:", "rssi_dbm", "finite"});
  const std::string inf = write_temp("inf.csv", "distance_m,rssi_dbm\ninf,-60\n");
  expect_input_error([&] { read_pathloss_csv(inf); }, {inf + ":2:", "distance_m"});
  const std::string text = write_temp("text.csv", "distance_m,rssi_dbm\n1,-60dB\n");
  expect_input_error([&] { read_pathloss_csv(text); }, {text + ":2:", "expected a number"});
  const std::string fields = write_temp("fields.csv", "distance_m,rssi_dbm\n1\n");
  expect_input_error([&] { read_pathloss_csv(fields); }, {fields + ":2:", "expected 2 fields"});
  const std::string header = write_temp("header.csv", "d,rssi\n1,-60\n");
  expect_input_error([&] { read_pathloss_csv(header); }, {"missing column 'distance_m'"});
  const std::string empty = write_temp("empty.csv", "");
  expect_input_error([&] { read_pathloss_csv(empty); }, {"empty file"});
  const std::string no_rows = write_temp("norows.csv", "distance_m,rssi_dbm\n");
  expect_input_error([&] { read_pathloss_csv(no_rows); }, {"no data rows"});
  const std::string zero = write_temp("zero.csv", "distance_m,rssi_dbm\n0,-60\n");
  expect_input_error([&] { read_pathloss_csv(zero); }, {zero + ":2:", "distance > 0"});
}

TEST(EventLog, ATimeBeyondTheEnginesClockIsRefusedWithItsLine) {
  // Issue 14: t = 1e13 s overflowed the microsecond counter (undefined; a track row at
  // t = -9223372036854.8). The reader refuses it; the conversion saturates besides.
  const std::string head =
      std::string(kEventLogMagic) + "\nt_s,type,v1,v2,v3,v4\n0,accel,0,0,9.8,\n";
  const std::string late = write_temp("late.log", head + "10000000000000,accel,0,0,9.8,\n");
  expect_input_error([&] { read_event_log(late); }, {late + ":4:", "t_s beyond +-1e12 s"});
  const std::string booted =
      write_temp("late_boot.log", head + "999999999999,accel,0,0,9.8,\n# boot\n2,accel,0,0,9.8,\n");
  expect_input_error([&] { read_event_log(booted); }, {booted + ":6:", "t_s beyond"});
  EXPECT_EQ(Timestamp::from_seconds(1e13).us(), Timestamp::from_seconds(9.2e12).us());
  EXPECT_EQ(Timestamp::from_seconds(-1e300).us(), Timestamp::from_seconds(-9.2e12).us());
  EXPECT_EQ(Timestamp::from_seconds(std::nan("")).us(), Timestamp::from_seconds(9.2e12).us());
  EXPECT_EQ(Timestamp::from_seconds(1.5).us(), 1500000);
}

TEST(EventLog, TheBlockReaderTakesLinesLongerThanItsBlockCrlfAndNoLastNewline) {
  // The reader cuts lines from 64 KiB blocks: a line of 200,000 characters (a beacon id) spans
  // several, Windows line ends are trimmed, and a last line without '\n' is read; the second
  // pass's view (values of some types only) sees the same times and types.
  const std::string long_id(200000, 'x');
  std::string text = std::string(kEventLogMagic) + "\r\nt_s,type,v1,v2,v3,v4\r\n";
  for (int k = 0; k < 3000; ++k) text += std::to_string(k) + ".5,accel,0.1,0.2,9.8,\r\n";
  text += "3000.5,advert," + long_id + ",-70,,\r\n";
  text += "3001.25,truth_pos,1.5,2.5,,";  // no line end
  const std::string path = write_temp("long_line.log", text);
  EventLogReader all(path);
  LogEvent e;
  std::size_t n = 0;
  while (all.next(&e)) {
    ++n;
    if (n == 3001) {
      EXPECT_EQ(e.type, EventType::kAdvert);
      EXPECT_EQ(e.beacon_id, long_id);
      EXPECT_EQ(e.v[0], -70);
    }
  }
  EXPECT_EQ(n, 3002u);
  EXPECT_EQ(e.type, EventType::kTruthPos);
  EXPECT_EQ(e.t_s, 3001.25);
  EXPECT_EQ(e.v[1], 2.5);
  EventLogReader times(path);
  times.values_only_for({EventType::kTruthPos});
  std::size_t m = 0;
  while (times.next(&e)) ++m;
  EXPECT_EQ(m, 3002u);
  EXPECT_EQ(e.v[0], 1.5);
}

TEST(InputError, ControlCharactersInTheReasonAreShownAsEscapes) {
  // A refusal that quotes a line of binary garbage stays one readable line.
  const InputError e("f.csv", 3, std::string("found 'a\x01\nb\x7f'"));
  EXPECT_STREQ(e.what(), "f.csv:3: found 'a\\x01\\x0ab\\x7f'");
}

TEST(Csv, TheViewSplitterAgreesWithTheStringSplitter) {
  // split_fields_into (views, one scratch buffer reused) and split_fields (strings) are one
  // splitter: the same fields for bare, spaced, quoted, doubled-quote, empty and overlong lines.
  std::vector<std::string> lines = {
      "a,b,c", " a , b ,", R"(x,"a,""b""",y)", R"("",",",""""")", "", ",,,,,,,,,,",
      "1.5,advert,\"id, with comma\",-70,,", R"(t,"open)", "  \"q\" tail ,z", "one",
      // quote-free lines (the word-at-a-time path): blanks and '\r' at either end of a field,
      // fields longer than a word, more fields than asked for, a lone blank field
      "  12.5 ,\taccel\t, -3.84901845 ,\r", "0.000000,accel,-3.84901845,-0.0814446229,9.23341142,",
      "a,b,c,d,e,f,g,h,i", "abcdefghijklmnopqrstuvwxyz,ABCDEFGHIJ", " ", "\t,\r", "x,,\r",
      // a separator followed by '-' (the byte after ',' in ASCII: a borrowing byte test flags
      // it), separators at the last byte of a word and at the first, a quote in the last word
      "0.5,-1,-2,-3,-4,", "1234567,abcdefg,", ",2345678,abcdefgh", "12345678,abc,de\"f\",g"};
  // And random lines over the bytes that matter.
  std::mt19937 rng(3);
  const char alphabet[] = {',', ',', '-', '.', '0', '9', 'a', ' ', '\t', '\r', '"', '+'};
  for (int k = 0; k < 3000; ++k) {
    std::string line(static_cast<std::size_t>(rng() % 40), ' ');
    for (char& c : line) c = alphabet[rng() % (k % 3 == 0 ? sizeof alphabet : sizeof alphabet - 2)];
    lines.push_back(line);
  }
  std::string scratch;
  for (const std::string& line : lines) {
    std::string_view views[5];
    bool open_view = false, open_string = false;
    const std::size_t n = split_fields_into(line, views, 4, &scratch, &open_view);
    const std::vector<std::string> strings = split_fields(line, ',', &open_string, 4);
    ASSERT_EQ(n, strings.size()) << line;
    for (std::size_t i = 0; i < n; ++i)
      EXPECT_EQ(std::string(views[i]), strings[i]) << line << " field " << i;
    EXPECT_EQ(open_view, open_string) << line;
  }
}

TEST(Csv, ParseFiniteGivesTheDoubleTheGeneralParserGives) {
  // parse_finite's plain-decimal shortcut against std::from_chars, bit for bit: random logs'
  // numbers (times, accelerations, quaternions, RSSI) at every length the shortcut takes and
  // past it, signs, leading and trailing zeros, and the forms it hands on (exponents, long
  // mantissas); then the refusals.
  std::mt19937_64 rng(11);
  std::vector<std::string> texts = {"0",
                                    "-0",
                                    "+0",
                                    "0.0",
                                    "-0.000",
                                    "5.",
                                    ".5",
                                    "-.25",
                                    "007.50",
                                    "123456789012345",
                                    "1234567890123456",
                                    "0.000000000000000000001",
                                    "1e3",
                                    "-2.5E-4",
                                    "9007199254740993",
                                    "1.00000000000000000000001",
                                    "+12.5",
                                    "-70",
                                    "1697040000.123456"};
  for (int k = 0; k < 200000; ++k) {
    const int int_digits = static_cast<int>(rng() % 12), frac_digits = static_cast<int>(rng() % 12);
    std::string t = rng() % 3 == 0 ? "-" : "";
    for (int d = 0; d < int_digits; ++d) t += static_cast<char>('0' + rng() % 10);
    if (int_digits == 0) t += '0';
    if (frac_digits > 0) t += '.';
    for (int d = 0; d < frac_digits; ++d) t += static_cast<char>('0' + rng() % 10);
    texts.push_back(t);
  }
  for (const std::string& t : texts) {
    double want = 0;
    const char* b = t.data() + (t[0] == '+' ? 1 : 0);
    const auto r = std::from_chars(b, t.data() + t.size(), want);
    ASSERT_TRUE(r.ec == std::errc() && r.ptr == t.data() + t.size()) << t;
    const double got = parse_finite(t, "f", 1, "v");
    ASSERT_EQ(std::memcmp(&got, &want, sizeof got), 0) << t << ": " << got << " vs " << want;
  }
  for (const std::string bad :
       {"", ".", "-", "+", "1.2.3", "1,5", "12a", "--1", "inf", "nan", "1e999"}) {
    EXPECT_THROW((void)parse_finite(bad, "f", 3, "v"), InputError) << bad;
  }
}

TEST(Csv, ALineOfSeparatorsIsSplitOnlyAsFarAsTheCallerNeeds) {
  // Issue 14: a 10 MB line of commas cost 566 MB (a string per field before the count was
  // checked). Splitting stops one field past the caller's limit; the rest stays one field.
  const std::string commas(1000000, ',');
  const std::vector<std::string> f = split_fields(commas, ',', nullptr, 6);
  ASSERT_EQ(f.size(), 7u);
  EXPECT_EQ(f.back().size(), commas.size() - 6);
  EXPECT_EQ(split_plain(commas, ',', 10).size(), 11u);
  // Below the limit nothing changes: a trailing separator is a trailing empty field for
  // split_fields (CSV), none for split_plain (the bare sensor formats); quoting still works.
  EXPECT_EQ(split_fields("a, b ,", ','), (std::vector<std::string>{"a", "b", ""}));
  EXPECT_EQ(split_plain("a;b;", ';', 64), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(split_fields(R"(x,"a,""b""",y)", ','), (std::vector<std::string>{"x", "a,\"b\"", "y"}));
  EXPECT_TRUE(split_fields("", ',').empty());

  const std::string log = write_temp(
      "commas.log", std::string(kEventLogMagic) + "\nt_s,type,v1,v2,v3,v4\n" + commas + "\n");
  expect_input_error([&] { read_event_log(log); },
                     {log + ":3:", "expected 6 fields", "found more"});
  const std::string csv = write_temp("commas.csv", "distance_m,rssi_dbm\n" + commas + "\n");
  expect_input_error([&] { read_pathloss_csv(csv); },
                     {csv + ":2:", "expected 2 fields, found more"});
}

TEST(Ranges, GroupsByTimeAndRejectsBadRows) {
  const Site site = load_site(write_temp("site2.json", kSite));
  const std::string p =
      write_temp("ranges.csv", "t_s,beacon_id,range_m\n1,b1,2\n0,b1,1\n1,b2,2\n0,7,3\n1,7,1.5\n");
  const auto fixes = read_ranges_csv(p, site);
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_EQ(fixes[0].t_s, 0);
  EXPECT_EQ(fixes[0].readings.size(), 2u);
  EXPECT_EQ(fixes[1].readings.size(), 3u);

  const std::string unknown = write_temp("unknown.csv", "t_s,beacon_id,range_m\n0,b1,1\n0,zz,2\n");
  expect_input_error([&] { read_ranges_csv(unknown, site); },
                     {unknown + ":3:", "unknown beacon id 'zz'"});
  const std::string twice = write_temp("twice.csv", "t_s,beacon_id,range_m\n0,b1,1\n0,b1,2\n");
  expect_input_error([&] { read_ranges_csv(twice, site); }, {twice + ":3:", "appears twice"});
  const std::string neg = write_temp("neg.csv", "t_s,beacon_id,range_m\n0,b1,-1\n");
  expect_input_error([&] { read_ranges_csv(neg, site); }, {neg + ":2:", "range >= 0"});
}

}  // namespace
}  // namespace indoorfuse::host

#include "indoorfuse/host/io/localizer_config.hpp"

namespace indoorfuse::host {
namespace {

TEST(LocalizerConfigJson, RoundTripsAndOverrides) {
  const std::string p =
      write_temp("cfg.json", R"({"mode": "seed-pf", "pf": {"particles": 800, "fix_sigma_m": 5},
    "trilateration": {"omega_m": null}, "steps": {"kappa": 0.48}})");
  const fusion::LocalizerConfig c = load_localizer_config(p, fusion::Mode::kBest);
  EXPECT_EQ(c.mode, fusion::Mode::kSeedPf);
  EXPECT_EQ(c.pf.filter.particles, 800u);
  EXPECT_EQ(c.pf.fix_sigma_m, 5);
  EXPECT_FALSE(c.trilateration.use_omega);
  EXPECT_NEAR(c.inertial.steps.detector.weinberg_kappa, 0.48, 1e-6);
  EXPECT_EQ(c.pf.filter.resample, fusion::ResamplePolicy::kEveryUpdate);  // from the seed preset
  // Writing and re-reading gives the same config.
  const std::string again = write_temp("cfg2.json", config_to_json(c).dump());
  const fusion::LocalizerConfig d = load_localizer_config(again, fusion::Mode::kLsq);
  EXPECT_EQ(config_to_json(d), config_to_json(c));
}

TEST(LocalizerConfigJson, RefusesUnknownKeysAndBadTypes) {
  const std::string typo = write_temp("typo.json", R"({"pf": {"particels": 10}})");
  expect_input_error([&] { load_localizer_config(typo, fusion::Mode::kBest); },
                     {"pf.particels", "unknown key"});
  const std::string type = write_temp("type.json", R"({"kf": {"q_m2": "small"}})");
  expect_input_error([&] { load_localizer_config(type, fusion::Mode::kBest); },
                     {"kf.q_m2", "finite number"});
  // A repeated key: nlohmann keeps the last one silently; refused with its name and line.
  const std::string twice =
      write_temp("twice.json", "{\"pf\": {\"particles\": 10,\n \"particles\": 20}}");
  expect_input_error([&] { load_localizer_config(twice, fusion::Mode::kBest); },
                     {twice + ":2:", "\"particles\" given twice"});
  const std::string mode = write_temp("mode.json", R"({"mode": "fastest"})");
  expect_input_error([&] { load_localizer_config(mode, fusion::Mode::kBest); }, {"unknown mode"});
}

TEST(LocalizerConfigJson, EveryKeyOfEveryPresetRoundTrips) {
  std::size_t leaves = 0;
  for (const fusion::Mode mode :
       {fusion::Mode::kLsq, fusion::Mode::kPdr, fusion::Mode::kKf, fusion::Mode::kPf,
        fusion::Mode::kSeedKf, fusion::Mode::kSeedPf, fusion::Mode::kBest}) {
    const fusion::LocalizerConfig c = fusion::LocalizerConfig::preset(mode);
    const nlohmann::json j = config_to_json(c);
    leaves = 0;
    for (auto it = j.begin(); it != j.end(); ++it)
      leaves += it.value().is_object() ? it.value().size() : 1;
    const std::string path = write_temp("preset.json", j.dump());
    EXPECT_EQ(config_to_json(load_localizer_config(path, fusion::Mode::kLsq)), j)
        << fusion::to_string(mode);
  }
  EXPECT_EQ(leaves, config_fields().size());  // the table writes every key it reads
  // Reals are written as the shortest decimal that reads back: 1.2, not 1.2000000476837158.
  EXPECT_EQ(
      config_to_json(fusion::LocalizerConfig::preset(fusion::Mode::kBest))["heights"]["device_m"]
          .dump(),
      "1.2");
}

TEST(LocalizerConfigJson, TheEnginesRefusalNamesTheKey) {
  const std::string eta =
      write_temp("eta.json", R"({"pf": {"particles": 100}, "rssi": {"eta": 2}})");
  expect_input_error([&] { load_localizer_config(eta, fusion::Mode::kBest); },
                     {"rssi.eta", "2", "out of the engine's range"});
  const std::string cutoff =
      write_temp("cutoff.json", R"({"steps": {"rate_hz": 50, "cutoff_hz": 30}})");
  expect_input_error([&] { load_localizer_config(cutoff, fusion::Mode::kBest); },
                     {"steps.", "out of the engine's range"});
  const std::string matrix =
      write_temp("matrix.json", R"({"imu": {"accel_matrix": [[1,0,0],[0,0,0],[0,0,1]]}})");
  expect_input_error([&] { load_localizer_config(matrix, fusion::Mode::kBest); },
                     {"imu.accel_matrix"});
}

TEST(LocalizerConfigJson, CalibrationFilesPlugInByPath) {
  // The shapes `indoorfuse calibrate accel|gyro|weinberg --json` write (extra keys are theirs).
  write_temp("cal_accel.json", R"({"bias_mps2": [0.1, -0.2, 0.3], "scale": [1.01, 0.99, 1.0],
    "matrix": [[1.01, 0, 0], [0, 0.99, 0], [0, 0, 1.0]], "method": "diagonal", "poses": 6})");
  write_temp("cal_gyro.json", R"({"bias_rps": [0.001, -0.002, 0.003], "segments": 4})");
  write_temp("cal_kappa.json", R"({"kappa": 0.47, "steps": 120})");
  const std::string cfg = write_temp("with_cal.json", R"({"mode": "best",
    "calibration": {"accel": "indoorfuse_cal_accel.json", "gyro": "indoorfuse_cal_gyro.json",
                    "weinberg": "indoorfuse_cal_kappa.json"}})");
  const fusion::LocalizerConfig c = load_localizer_config(cfg, fusion::Mode::kBest);
  EXPECT_FLOAT_EQ(c.inertial.accel_calibration.bias_mps2.y, -0.2f);
  EXPECT_FLOAT_EQ(c.inertial.accel_calibration.matrix[1][1], 0.99f);
  EXPECT_FLOAT_EQ(c.inertial.gyro_bias_rps.z, 0.003f);
  EXPECT_FLOAT_EQ(c.inertial.steps.detector.weinberg_kappa, 0.47f);
  EXPECT_EQ(config_to_json(c)["imu"]["gyro_bias_rps"][2].get<double>(), 0.003);
  // One walk leaves the step-scale prior as the preset has it; two or more set it.
  EXPECT_EQ(c.pf.filter.step_scale_init_sigma,
            fusion::LocalizerConfig::preset(fusion::Mode::kBest).pf.filter.step_scale_init_sigma);
  write_temp("cal_kappa2.json", R"({"kappa": 0.41, "steps": 240, "step_scale_init_sigma": 0.08})");
  const std::string cfg2 = write_temp(
      "with_cal2.json", R"({"calibration": {"weinberg": "indoorfuse_cal_kappa2.json"}})");
  const fusion::LocalizerConfig c2 = load_localizer_config(cfg2, fusion::Mode::kBest);
  EXPECT_FLOAT_EQ(c2.inertial.steps.detector.weinberg_kappa, 0.41f);
  EXPECT_FLOAT_EQ(c2.pf.filter.step_scale_init_sigma, 0.08f);
  write_temp("cal_kappa_bad.json", R"({"kappa": 0.41, "step_scale_init_sigma": "wide"})");
  const std::string bad = write_temp(
      "with_cal_bad.json", R"({"calibration": {"weinberg": "indoorfuse_cal_kappa_bad.json"}})");
  expect_input_error([&] { load_localizer_config(bad, fusion::Mode::kBest); },
                     {"step_scale_init_sigma"});
  const std::string wrong =
      write_temp("wrong_cal.json", R"({"calibration": {"accel": "indoorfuse_cal_gyro.json"}})");
  expect_input_error([&] { load_localizer_config(wrong, fusion::Mode::kBest); },
                     {"cal_gyro.json", "calibrate accel --json", "bias_mps2"});
  const std::string missing =
      write_temp("missing_cal.json", R"({"calibration": {"gyro": "nope.json"}})");
  expect_input_error([&] { load_localizer_config(missing, fusion::Mode::kBest); },
                     {"nope.json", "cannot open"});
  const std::string unknown =
      write_temp("unknown_cal.json", R"({"calibration": {"magnetometer": "x.json"}})");
  expect_input_error([&] { load_localizer_config(unknown, fusion::Mode::kBest); },
                     {"calibration.magnetometer"});
}

TEST(LocalizerConfigJson, FlagsOverrideOnlyWhenGiven) {
  const std::string p =
      write_temp("owner.json", R"({"mode": "pf", "pf": {"particles": 321, "seed": 9}})");
  fusion::LocalizerConfig c =
      effective_config(p, std::nullopt, std::nullopt, std::nullopt, kMaxValidatedParticles);
  EXPECT_EQ(c.mode, fusion::Mode::kPf);
  EXPECT_EQ(c.pf.filter.particles, 321u);
  EXPECT_EQ(c.pf.filter.seed, 9u);
  c = effective_config(p, std::string("best"), std::size_t{700}, std::uint64_t{4},
                       kMaxValidatedParticles);
  EXPECT_EQ(c.mode, fusion::Mode::kBest);
  EXPECT_TRUE(c.pf.tight);  // best's preset under the file's values
  EXPECT_EQ(c.pf.filter.particles, 700u);
  EXPECT_EQ(c.pf.filter.seed, 4u);
  EXPECT_THROW(effective_config("", std::nullopt, std::size_t{kMaxValidatedParticles + 1},
                                std::nullopt, kMaxValidatedParticles),
               InputError);
}

TEST(PresetFiles, EachIsItsPresetAndReadsBackToIt) {
  for (const char* name : {"lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best"}) {
    fusion::Mode mode;
    ASSERT_EQ(fusion::parse_mode(name, &mode), Status::kOk);
    const std::string path = std::string(INDOORFUSE_SOURCE_DIR) + "/presets/" + name + ".json";
    const nlohmann::json file = read_json_file(path);
    EXPECT_EQ(file, config_to_json(fusion::LocalizerConfig::preset(mode)))
        << path << " is stale: regenerate the presets (presets/README.md)";
    EXPECT_EQ(config_to_json(load_localizer_config(path, fusion::Mode::kLsq)), file) << path;
  }
}

TEST(ConfigReference, DocsConfigMdIsWhatTheTableGives) {
  const std::string path = std::string(INDOORFUSE_SOURCE_DIR) + "/docs/config.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), config_reference_markdown())
      << "docs/config.md is stale: regenerate it with `build/bin/indoorfuse config --reference > "
         "docs/config.md`";
}

}  // namespace
}  // namespace indoorfuse::host

namespace {

TEST(EventLog, ABootMarkerJoinsTheRestartedClockAndOtherCommentsAreNotMarkers) {
  const std::string path = indoorfuse::test::temp_dir() + "boot.log";
  std::ofstream(path)
      << "# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n# bootstrap: a comment, not a marker\n"
         "1.0,accel,0,0,9.8,\n2.5,accel,0,0,9.8,\n# dropped 7 events\n# boot\n0.25,accel,0,0,9.8,\n"
         "1.0,scan_end,,,,\n# boot\n0.5,accel,0,0,9.8,\n";
  const indoorfuse::host::EventLog log = indoorfuse::host::read_event_log(path);
  ASSERT_EQ(log.events.size(), 5u);
  EXPECT_EQ(log.boots, 2u);
  EXPECT_EQ(log.dropped_events, 7u);
  EXPECT_DOUBLE_EQ(log.events[2].t_s, 2.75);
  EXPECT_DOUBLE_EQ(log.events[3].t_s, 3.5);
  EXPECT_DOUBLE_EQ(log.events[4].t_s, 4.0);
  // Without a marker, a clock that goes back is still refused.
  std::ofstream(path) << "# indoorfuse event log "
                         "v1\nt_s,type,v1,v2,v3,v4\n1.0,accel,0,0,9.8,\n0.5,accel,0,0,9.8,\n";
  EXPECT_THROW((void)indoorfuse::host::read_event_log(path), indoorfuse::host::InputError);
}

}  // namespace

namespace {

/// Collects the names the core's config visitor walks.
struct Names {
  std::set<std::string> names;
  template <class T>
  void real(const char* n, int, T&) {
    names.insert(n);
  }
  template <class T>
  void real64(const char* n, int, T&) {
    names.insert(n);
  }
  template <class T>
  void flag(const char* n, int, T&) {
    names.insert(n);
  }
  template <class T>
  void integer(const char* n, int, T&) {
    names.insert(n);
  }
  template <class T>
  void duration(const char* n, int, T&) {
    names.insert(n);
  }
  template <class T>
  void enumeration(const char* n, int, T&) {
    names.insert(n);
  }
};

TEST(ConfigVisit, TheCoreVisitorWalksEveryKeyOfTheConfigFileSchema) {
  // The device's binary config (site image) is written and read through visit_config; a key
  // the host's field table has and the visitor lacks would silently not reach the device.
  indoorfuse::fusion::LocalizerConfig c;
  Names v;
  indoorfuse::fusion::visit_config(c, v);
  std::set<std::string> host;
  for (const indoorfuse::host::ConfigField& f : indoorfuse::host::config_fields()) {
    host.insert(f.section.empty() ? f.key : f.section + "." + f.key);
  }
  EXPECT_EQ(v.names, host);
}

}  // namespace

namespace {

TEST(JsonReader, ANumberTooLargeForTheParserIsARefusalWithItsLine) {
  // Found by fuzz_site: nlohmann's out_of_range escaped parse_json_text (not an InputError).
  const std::string text =
      "{\n  \"beacons\": [\n    {\"id\": \"a\", \"x_m\": 0, \"y_m\": -57.30169e38720788856}\n  "
      "]\n}\n";
  try {
    (void)indoorfuse::host::parse_site_text(text, "big.site.json");
    FAIL() << "accepted";
  } catch (const indoorfuse::host::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("big.site.json:3:"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace indoorfuse::host {
namespace {

TEST(FloorMap, AnIlcPlanBecomesWallsInTheFloorsMetres) {
  // A 0.001 x 0.002 degree plan with one square shop inside: the plan's box is 0..100 x 0..50 m.
  const std::string geo = write_temp("plan.geojson", R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "properties": {"type": "floor"}, "geometry": {"type": "MultiPolygon",
     "coordinates": [[[[120.000, 30.000], [120.002, 30.000], [120.002, 30.001], [120.000, 30.001], [120.000, 30.000]]]]}},
    {"type": "Feature", "properties": {"name": "shop"}, "geometry": {"type": "Polygon",
     "coordinates": [[[120.001, 30.0002], [120.0012, 30.0002], [120.0012, 30.0004], [120.001, 30.0004], [120.001, 30.0002]]]}},
    {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [120.0, 30.0]}}]})");
  const std::string info =
      write_temp("floor_info.json", R"({"map_info": {"height": 50, "width": 100}})");
  const FloorMap m = load_ilc_floor_map(geo, info);
  EXPECT_EQ(m.polygons, 2u);
  ASSERT_EQ(m.walls.size(), 8u);
  EXPECT_DOUBLE_EQ(m.bounds.max_x_m, 100);
  EXPECT_DOUBLE_EQ(m.bounds.max_y_m, 50);
  // The shop's first edge: (50, 10) -> (60, 10).
  EXPECT_NEAR(m.walls[4].x1_m, 50, 1e-6);
  EXPECT_NEAR(m.walls[4].y1_m, 10, 1e-6);
  EXPECT_NEAR(m.walls[4].x2_m, 60, 1e-6);
  EXPECT_NEAR(m.walls[4].y2_m, 10, 1e-6);

  expect_input_error(
      [&] {
        load_ilc_floor_map(geo, write_temp("bad_info.json", R"({"map_info": {"width": 5}})"));
      },
      {"bad_info.json", "map_info"});
  expect_input_error(
      [&] { load_ilc_floor_map(write_temp("empty.geojson", R"({"features": []})"), info); },
      {"empty.geojson", "no polygon"});
  expect_input_error(
      [&] {
        load_ilc_floor_map(
            write_temp("odd.geojson", R"({"features": [{"geometry": {"type": "Polygon",
          "coordinates": [[[1, "a"]]]}}]})"),
            info);
      },
      {"odd.geojson", "longitude"});
  expect_input_error([&] { load_ilc_floor_map(write_temp("nojson.geojson", "{"), info); },
                     {"nojson.geojson", "JSON"});
}

}  // namespace
}  // namespace indoorfuse::host

namespace indoorfuse::host {
namespace {

TEST(Site, RoomsAreNamedPolygonsThatRoundTrip) {
  const Site s = parse_site_text(R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}],
    "rooms": [{"name": "kitchen", "floor": 1, "polygon": [[0, 0], [4, 0], [4, 3], [0, 3]]},
              {"name": "hall", "polygon": [[4, 0], [9, 0], [9, 3]]}]})",
                                 "rooms.json");
  ASSERT_EQ(s.rooms.size(), 2u);
  EXPECT_EQ(s.rooms[0].name, "kitchen");
  EXPECT_EQ(s.rooms[0].floor, 1);
  EXPECT_EQ(s.rooms[1].floor, 0);
  EXPECT_EQ(s.rooms[1].polygon[2][0], 9);
  const Site back = parse_site_text(site_to_json(s), "back.json");
  ASSERT_EQ(back.rooms.size(), 2u);
  EXPECT_EQ(back.rooms[0].polygon, s.rooms[0].polygon);
  const char* base = R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}], "rooms": )";
  expect_input_error(
      [&] {
        parse_site_text(std::string(base) + R"([{"polygon": [[0,0],[1,0],[1,1]]}]})", "r1.json");
      },
      {"r1.json", "name"});
  expect_input_error(
      [&] {
        parse_site_text(std::string(base) + R"([{"name": "x", "polygon": [[0,0],[1,0]]}]})",
                        "r2.json");
      },
      {"r2.json", "at least 3"});
  expect_input_error(
      [&] {
        parse_site_text(
            std::string(base) +
                R"([{"name": "x", "polygon": [[0,0],[1,0],[1,1]]}, {"name": "x", "polygon": [[0,0],[1,0],[1,1]]}]})",
            "r3.json");
      },
      {"r3.json", "duplicate room"});
  expect_input_error(
      [&] { parse_site_text(std::string(base) + R"([{"name": "x", "poly": []}]})", "r4.json"); },
      {"r4.json", "unknown room key"});
}

}  // namespace
}  // namespace indoorfuse::host
