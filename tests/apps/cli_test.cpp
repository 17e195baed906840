// The indoorfuse CLI as a user scripts it: exit codes, error messages, JSON keys.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "test_support.hpp"

namespace {

struct Result {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

/// Runs the CLI; `with_stderr` merges stderr into the captured output.
Result run(const std::string& args, bool with_stderr) {
  const std::string cmd =
      std::string(INDOORFUSE_CLI_PATH) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* pipe = popen(cmd.c_str(), "r");
  Result r;
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) r.out += buf;
  const int status = pipe ? pclose(pipe) : -1;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Result run_cli(const std::string& args) { return run(args, true); }
Result run_cli_stdout(const std::string& args) { return run(args, false); }

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = indoorfuse::test::temp_dir() + "cli_" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kSite = R"({"beacons": [
  {"id": "b1", "x_m": 0, "y_m": 0},
  {"id": "b2", "x_m": 3.5, "y_m": 0},
  {"id": "b3", "x_m": 1.75, "y_m": 4.6},
  {"id": "c1", "x_m": 1, "y_m": 0},
  {"id": "c2", "x_m": 2, "y_m": 0}
]})";

TEST(Cli, HelpForEveryCommand) {
  for (const char* cmd : {"", "calibrate", "calibrate pathloss", "trilaterate", "demo"}) {
    const Result r = run_cli(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("--help"), std::string::npos) << cmd;
  }
}

TEST(Cli, CalibratePathlossJson) {
  // Noise-free sweep of RSSI(1 m) = -60 dBm, gamma = 2: the fit must return exactly that.
  std::string csv = "distance_m,rssi_dbm\n";
  for (double d : {0.5, 1.0, 2.0, 4.0, 8.0}) {
    char line[64];
    std::snprintf(line, sizeof line, "%g,%.9f\n", d, -60.0 - 20.0 * std::log10(d));
    csv += line;
  }
  const std::string p = write_temp("sweep.csv", csv);
  const Result r = run_cli_stdout("calibrate pathloss --input " + p + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["gamma"].get<double>(), 2.0, 1e-4);
  EXPECT_NEAR(j["rssi_at_1m_dbm"].get<double>(), -60.0, 1e-3);
  for (const char* key : {"n", "mean_db", "std_db", "min_db", "max_db", "range_db", "p25_db",
                          "p50_db", "p75_db", "p90_db", "iqr_db"}) {
    EXPECT_TRUE(j["residual"].contains(key)) << key;
  }
  const Result fixed =
      run_cli_stdout("calibrate pathloss --input " + p + " --rssi-at-1m -60 --json");
  ASSERT_EQ(fixed.exit_code, 0);
  EXPECT_NEAR(nlohmann::json::parse(fixed.out)["gamma"].get<double>(), 2.0, 1e-4);
}

/// `indoorfuse trilaterate ARGS --json`, parsed; an empty array when it failed.
nlohmann::json trilaterate_json(const std::string& args) {
  const Result r = run_cli_stdout("trilaterate " + args + " --json");
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.out;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::array();
}

TEST(Cli, TrilaterateJsonStatuses) {
  const std::string site = write_temp("site.json", kSite);
  // t=0 exact ranges to (1, 2); t=1 only two beacons; t=2 collinear beacons; t=3 circles apart.
  const std::string ranges = write_temp("ranges.csv",
                                        "t_s,beacon_id,range_m\n"
                                        "0,b1,2.2360680\n0,b2,3.2015621\n0,b3,2.7060118\n"
                                        "1,b1,1\n1,b2,2\n"
                                        "2,b1,1\n2,c1,1\n2,c2,1.4\n"
                                        "3,b1,0.5\n3,b2,0.5\n3,b3,4\n");
  const auto j = trilaterate_json("--site " + site + " --ranges " + ranges);
  ASSERT_EQ(j.size(), 4u);
  EXPECT_EQ(j[0]["status"], "ok");
  EXPECT_NEAR(j[0]["x_m"].get<double>(), 1.0, 1e-4);
  EXPECT_NEAR(j[0]["y_m"].get<double>(), 2.0, 1e-4);
  EXPECT_EQ(j[0]["t_s"], 0.0);
  EXPECT_EQ(j[1]["status"], "too_few_beacons");
  EXPECT_TRUE(j[1]["x_m"].is_null());
  EXPECT_EQ(j[2]["status"], "ill_conditioned");
  // 0.5 + 0.5 m against beacons 3.5 m apart: with the default 1 m range sigma that is a miss
  // of 2.5 m, within the 4.2 m a pair may miss by, and the residuals (1.35, 1.35, 0 m) are
  // within the noise too: a fix. The seed's strict test refuses it.
  EXPECT_EQ(j[3]["status"], "ok");
  EXPECT_LT(j[3]["weighted_residual_sq"].get<double>(), 10.8);
  const auto strict = trilaterate_json("--site " + site + " --ranges " + ranges + " --strict");
  EXPECT_EQ(strict[3]["status"], "no_intersection");
  EXPECT_EQ(strict[0]["status"], "ok");
  // Ranges claimed good to 10 cm: the graceful pair test refuses the miss too.
  const std::string sd = write_temp("ranges_sd.csv",
                                    "t_s,beacon_id,range_m,range_sd_m\n"
                                    "3,b1,0.5,0.1\n3,b2,0.5,0.1\n3,b3,4,0.1\n");
  const auto tight = trilaterate_json("--site " + site + " --ranges " + sd);
  EXPECT_EQ(tight[0]["status"], "no_intersection");

  const Result omega = run_cli_stdout("trilaterate --site " + site + " --ranges " + ranges +
                                      " --omega 0.5 5 --json");
  EXPECT_EQ(nlohmann::json::parse(omega.out)[0]["status"], "outside_omega");
}

TEST(Cli, TrilaterateFromRssiWithTheSitesPathLoss) {
  // RSSI from the site's own log-distance models at (1, 2): the fix lands there, weighted by the
  // model's range variances (the engine's Gauss-Newton); a site without calibration is refused.
  const std::string site = write_temp("site_pl.json", R"({"beacons": [
    {"id": "b1", "x_m": 0, "y_m": 0, "rssi_at_1m_dbm": -59, "path_loss_exponent": 2},
    {"id": "b2", "x_m": 3.5, "y_m": 0, "rssi_at_1m_dbm": -61, "path_loss_exponent": 1.8, "shadowing_sigma_db": 5},
    {"id": "b3", "x_m": 1.75, "y_m": 4.6, "rssi_at_1m_dbm": -58, "path_loss_exponent": 2.2}
  ]})");
  auto rssi = [](double p0, double g, double d) { return p0 - 10 * g * std::log10(d); };
  const double d1 = std::hypot(1, 2), d2 = std::hypot(2.5, 2), d3 = std::hypot(0.75, 2.6);
  char rows[256];
  std::snprintf(rows, sizeof rows, "t_s,beacon_id,rssi_dbm\n0,b1,%.6f\n0,b2,%.6f\n0,b3,%.6f\n", rssi(-59, 2, d1),
                rssi(-61, 1.8, d2), rssi(-58, 2.2, d3));
  const std::string readings = write_temp("rssi.csv", rows);
  const auto j = trilaterate_json("--site " + site + " --ranges " + readings + " --rssi");
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["status"], "ok");
  EXPECT_NEAR(j[0]["x_m"].get<double>(), 1.0, 1e-3);
  EXPECT_NEAR(j[0]["y_m"].get<double>(), 2.0, 1e-3);
  const Result bare = run_cli("trilaterate --site " + write_temp("site_bare.json", kSite) + " --ranges " +
                              readings + " --rssi");
  EXPECT_EQ(bare.exit_code, 2);
  EXPECT_NE(bare.out.find("--rssi needs rssi_at_1m_dbm"), std::string::npos) << bare.out;
}

TEST(Cli, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  namespace fs = std::filesystem;
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string log = indoorfuse::test::temp_dir() + "keep.log";
  fs::copy_file(data + "golden.log", log, fs::copy_options::overwrite_existing);
  const auto size = fs::file_size(log);
  const Result run = run_cli("run --site " + data + "golden.site.json --log " + log + " --out " + log);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("--out " + log + " is the --log input"), std::string::npos) << run.out;
  EXPECT_EQ(fs::file_size(log), size);
  const std::string twin = indoorfuse::test::temp_dir() + "twin.out";
  const Result sim = run_cli("simulate --scenario fc132 --out " + twin + " --site-out " + twin);
  EXPECT_EQ(sim.exit_code, 2);
  EXPECT_NE(sim.out.find("--out and --site-out name the same file"), std::string::npos) << sim.out;
  const Result imp = run_cli("import xio-fusion --input " + log + " --out " + log);
  EXPECT_EQ(imp.exit_code, 2);
  EXPECT_EQ(fs::file_size(log), size);
}

TEST(Cli, NoCommandWritesANonFiniteNumber) {
  // Issue 14: a reading finite in its file but not in the log's units (1e308 g in m/s^2), and
  // scenario values that overflow the simulation, were written as inf / nan with exit 0.
  namespace fs = std::filesystem;
  const std::string dir = indoorfuse::test::temp_dir() + "nonfinite/";
  fs::create_directories(dir);
  const std::string xio = write_temp("huge_xio.csv", "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),"
                                                     "Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),"
                                                     "Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)\n"
                                                     "0,0,0,0,0,0,1,0,0,0\n0.01,0,0,0,1e308,0,1,0,0,0\n");
  const Result imp = run_cli("import xio-fusion --input " + xio + " --out " + dir + "x.log");
  EXPECT_EQ(imp.exit_code, 2) << imp.out;
  EXPECT_NE(imp.out.find(xio + ": v1 of the accel event at t = 0.01 s would be written as inf"), std::string::npos) << imp.out;
  EXPECT_FALSE(fs::exists(dir + "x.log"));

  std::ifstream in(std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios/fc132.json");
  nlohmann::json sc = nlohmann::json::parse(in);
  sc["walker"] = {{"sway_mps2", 1e300}, {"kappa_true", 1e-300}};
  const std::string scenario = write_temp("overflow_scenario.json", sc.dump());
  const Result sim = run_cli("simulate --scenario " + scenario + " --out " + dir + "s.log --site-out " + dir + "s.site.json");
  EXPECT_EQ(sim.exit_code, 2) << sim.out;
  EXPECT_NE(sim.out.find("the simulation overflowed, nothing written"), std::string::npos) << sim.out;
  EXPECT_NE(sim.out.find("would be written as nan"), std::string::npos) << sim.out;
  EXPECT_FALSE(fs::exists(dir + "s.log"));
  EXPECT_FALSE(fs::exists(dir + "s.site.json"));
}

TEST(Cli, AFolderImportNamesEveryFileItSkippedAndRefusesAnUnreadableOne) {
  // Issue 14: a folder import dropped a file it could not use or read, silently (6 recordings
  // instead of 7, exit 0).
  namespace fs = std::filesystem;
  const std::string dir = indoorfuse::test::temp_dir() + "skips/";
  fs::create_directories(dir + "in");
  const std::string header = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),"
                             "Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),"
                             "Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)\n";
  std::ofstream(dir + "in/a.csv") << header << "0,0,0,0,0,0,1,0,0,0\n0.01,0,0,0,0,0,1,0,0,0\n";
  std::ofstream(dir + "in/notes.txt") << "taken on a Tuesday\n";
  const Result ok = run_cli("import xio-fusion --input " + dir + "in --out " + dir + "out/");
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("skipped " + dir + "in/notes.txt: not one of the x-io Fusion sensor logs"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("1 file(s) under " + dir + "in skipped"), std::string::npos) << ok.out;
  // A file that cannot be read at all is an error naming it, and nothing is written.
  fs::create_symlink(dir + "in/gone.csv", dir + "in/b.csv");
  const Result bad = run_cli("import xio-fusion --input " + dir + "in --out " + dir + "out2/");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find(dir + "in/b.csv: cannot read: a broken link"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir + "out2/a.log"));
}

TEST(Cli, AFailingCommandLeavesNoPartialOutput) {
  namespace fs = std::filesystem;
  const std::string dir = indoorfuse::test::temp_dir() + "partial/";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // simulate: the site cannot be written (its folder is a file), so the log is not left either.
  const std::string blocker = dir + "not_a_folder";
  std::ofstream(blocker) << "x";
  const Result sim = run_cli("simulate --scenario fc132 --out " + dir + "walk.log --site-out " + blocker + "/site.json");
  EXPECT_EQ(sim.exit_code, 2) << sim.out;
  EXPECT_FALSE(fs::exists(dir + "walk.log"));
  EXPECT_FALSE(fs::exists(dir + "walk.log.part"));
  // import with --site-out for a format without beacons: refused, no log written.
  const std::string xio = write_temp("partial_xio.csv", "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),"
                                                        "Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),"
                                                        "Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)\n"
                                                        "0,0,0,0,0,0,1,0,0,0\n0.01,0,0,0,0,0,1,0,0,0\n");
  const Result imp = run_cli("import xio-fusion --input " + xio + " --out " + dir + "x.log --site-out " + dir + "x.site.json");
  EXPECT_EQ(imp.exit_code, 2) << imp.out;
  EXPECT_NE(imp.out.find("no site to write"), std::string::npos) << imp.out;
  EXPECT_FALSE(fs::exists(dir + "x.log"));
  // And when everything succeeds, no part file remains.
  const Result ok = run_cli("simulate --scenario fc132 --out " + dir + "ok.log --site-out " + dir + "ok.site.json");
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_TRUE(fs::exists(dir + "ok.log") && fs::exists(dir + "ok.site.json"));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".part") << e.path();
}

TEST(Cli, ValuesWithoutAMeaningAreRefusedWithTheirName) {
  // A cutoff whose filter coefficients underflow (it printed -nan), a NaN time interval (an
  // undefined float-to-integer conversion).
  const Result tiny = run_cli("design butterworth --order 4 --cutoff-hz 1e-300 --rate-hz 128");
  EXPECT_EQ(tiny.exit_code, 2);
  EXPECT_EQ(tiny.out.find("nan"), std::string::npos) << tiny.out;
  EXPECT_NE(tiny.out.find("--cutoff-hz"), std::string::npos) << tiny.out;
  const std::string walk = write_temp("walk_nan.csv", "t_s,ax_mps2,ay_mps2,az_mps2\n0,0,0,9.8\n0.01,0,0,9.8\n");
  for (const char* v : {"nan", "-5", "1e300"}) {
    const Result r = run_cli(std::string("steps --input ") + walk + " --min-interval-ms " + v);
    EXPECT_EQ(r.exit_code, 2) << v;
    EXPECT_NE(r.out.find("--min-interval-ms"), std::string::npos) << v << "\n" << r.out;
  }
  // Still-period windows: NaN or negative meant the largest window.
  const std::string imu = write_temp("still.csv", "t_s,ax_mps2,ay_mps2,az_mps2,gx_rps,gy_rps,gz_rps\n0,0,0,9.8,0,0,0\n0.01,0,0,9.8,0,0,0\n");
  for (const char* flag : {"--still-window-s", "--still-min-s", "--still-std"}) {
    for (const char* v : {"nan", "-1"}) {
      const Result r = run_cli("calibrate gyro --input " + imu + " " + flag + " " + v);
      EXPECT_EQ(r.exit_code, 2) << flag << " " << v;
      EXPECT_NE(r.out.find(std::string(flag) + " must be in"), std::string::npos) << flag << " " << v << "\n" << r.out;
    }
  }
  // Seeds that wrapped: -1 became 2^64 - 1, 2^64 something else, silently.
  for (const char* v : {"-1", "18446744073709551616", "+3", "1e3"}) {
    const Result r = run_cli(std::string("simulate --scenario fc132 --out ") + indoorfuse::test::temp_dir() + "seed.log --seed " + v);
    EXPECT_EQ(r.exit_code, 2) << v;
    EXPECT_NE(r.out.find("--seed: expected a whole number from 0 to 18446744073709551615"), std::string::npos) << v << "\n" << r.out;
  }
}

TEST(Cli, BadInputExitsTwoWithFileAndLine) {
  const std::string site = write_temp("site2.json", kSite);
  struct Case {
    std::string args;
    std::string expect;
  };
  const std::string nan = write_temp("nan.csv", "distance_m,rssi_dbm\n1,-60\n2,NaN\n");
  const std::string empty = write_temp("empty.csv", "");
  const std::string unknown = write_temp("unknown.csv", "t_s,beacon_id,range_m\n0,b1,1\n0,b9,1\n");
  const std::string inf_range = write_temp("inf.csv", "t_s,beacon_id,range_m\n0,b1,inf\n");
  const std::string dup_site =
      write_temp("dup.json",
                 "{\"beacons\": [\n{\"id\": \"x\", \"x_m\": 0, \"y_m\": 0},\n"
                 "{\"id\": \"x\", \"x_m\": 1, \"y_m\": 0}]}");
  const std::string ok_ranges = write_temp("ok.csv", "t_s,beacon_id,range_m\n0,x,1\n");
  const Case cases[] = {
      {"calibrate pathloss --input " + nan, nan + ":3:"},
      {"calibrate pathloss --input " + empty, "empty file"},
      {"calibrate pathloss --input /nonexistent.csv", "cannot open file"},
      {"trilaterate --site " + site + " --ranges " + unknown,
       unknown + ":3: unknown beacon id 'b9'"},
      {"trilaterate --site " + site + " --ranges " + inf_range, inf_range + ":2:"},
      {"trilaterate --site " + dup_site + " --ranges " + ok_ranges, dup_site + ":3: duplicate"},
      {"trilaterate --site " + site + " --ranges " + empty, "empty file"},
      {"trilaterate --site " + site, "--ranges is required"},
      {"calibrate pathloss --input " + nan + " --rssi-at-1m abc", "rssi-at-1m"},
  };
  for (const Case& c : cases) {
    const Result r = run_cli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
  }
}

TEST(Cli, TheConfigOwnsTheParticleCountAndConfigPrintReadsBack) {
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string input = "--site " + data + "golden.site.json --log " + data + "golden.log ";
  // A config's pf.particles is what runs; --particles overrides it only when given.
  const std::string cfg = write_temp("particles.json", R"({"mode": "best", "pf": {"particles": 300}})");
  auto ran = nlohmann::json::parse(run_cli_stdout("run " + input + "--config " + cfg + " --json").out);
  EXPECT_EQ(ran["config"]["pf"]["particles"].get<int>(), 300);
  ran = nlohmann::json::parse(run_cli_stdout("run " + input + "--config " + cfg + " --particles 200 --json").out);
  EXPECT_EQ(ran["config"]["pf"]["particles"].get<int>(), 200);
  // `config --print` writes a file `run --config` takes, giving the same run as the preset.
  const Result printed = run_cli_stdout("config --print --mode best");
  ASSERT_EQ(printed.exit_code, 0) << printed.out;
  const std::string full = write_temp("printed.json", printed.out);
  // (The printed file says where to start, "start": "known" at start_m, and a config's start
  // is honoured; both runs are given the same --start.)
  const auto a = nlohmann::json::parse(run_cli_stdout("run " + input + "--config " + full + " --particles 500 --seed 1 --start first-fix --json").out);
  const auto b = nlohmann::json::parse(run_cli_stdout("run " + input + "--mode best --particles 500 --seed 1 --start first-fix --json").out);
  EXPECT_EQ(a["mean_m"], b["mean_m"]);
  EXPECT_EQ(a["config"], b["config"]);
  EXPECT_EQ(a["start"], "first-fix");
  // Without --start: a config file that sets a start is honoured, else first-fix for radio modes.
  const auto honoured = nlohmann::json::parse(run_cli_stdout("run " + input + "--config " + full + " --json").out);
  EXPECT_EQ(honoured["start"], "config");
  EXPECT_EQ(honoured["config"]["start"], "known");
  const auto by_default = nlohmann::json::parse(run_cli_stdout("run " + input + "--config " + cfg + " --json").out);
  EXPECT_EQ(by_default["start"], "first-fix");
  EXPECT_EQ(by_default["config"]["start"], "first_fix");
  const auto pdr = nlohmann::json::parse(run_cli_stdout("run " + input + "--mode pdr --json").out);
  EXPECT_EQ(pdr["start"], "truth");
  const Result no = run_cli("run " + input + "--mode pdr --start first-fix");
  EXPECT_EQ(no.exit_code, 2);
  EXPECT_NE(no.out.find("pdr (dead reckoning alone) needs a known start"), std::string::npos) << no.out;
  // A bad value is refused with its key, before anything runs.
  const std::string bad = write_temp("bad_eta.json", R"({"rssi": {"eta": 0}})");
  const Result refused = run_cli("run " + input + "--config " + bad);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.out.find("rssi.eta"), std::string::npos) << refused.out;
  EXPECT_EQ(run_cli("config").exit_code, 2);
}

TEST(Cli, EvalScoresATrackAsRunDoes) {
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string args = "--site " + data + "golden.site.json --log " + data +
                           "golden.log --mode best --particles 500 --seed 1 --start truth --json";
  const auto ran = nlohmann::json::parse(run_cli_stdout("run " + args).out);
  ASSERT_TRUE(ran.contains("coverage"));
  EXPECT_GT(ran["coverage"]["two_sigma_pct"].get<double>(), ran["coverage"]["one_sigma_pct"].get<double>());
  const Result r = run_cli_stdout("eval --track " + data + "golden.best.track.csv --truth " + data +
                                  "golden.log --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"n", "mean_m", "std_m", "min_m", "max_m", "range_m", "p25_m", "p50_m", "p75_m",
                        "p90_m", "iqr_m"}) {
    ASSERT_TRUE(j.contains(k)) << k;
    // The committed track is the one `run` makes (to 6 decimals in the CSV).
    EXPECT_NEAR(j[k].get<double>(), ran[k].get<double>(), 1e-5) << k;
  }
  EXPECT_EQ(j["cdf"].size(), 21u);
  // The text form has the table and the CDF as data too.
  const Result text = run_cli_stdout("eval --track " + data + "golden.best.track.csv --truth " + data + "golden.log");
  EXPECT_NE(text.out.find("error CDF [m]"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("p75"), std::string::npos) << text.out;
}

TEST(Cli, EvalRefusesWhatItCannotScore) {
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  // A track after the truth's end: nothing to score, not a perfect score.
  const std::string late = write_temp("late.csv", "t_s,x_m,y_m\n1000,0,0\n");
  Result r = run_cli("eval --track " + late + " --truth " + data + "golden.log");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("nothing to score"), std::string::npos) << r.out;
  // A log without truth.
  const std::string bare = write_temp("bare.log", "# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n0,scan_end,,,,\n");
  r = run_cli("eval --track " + data + "golden.best.track.csv --truth " + bare);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no truth_pos"), std::string::npos) << r.out;
}

TEST(Cli, DemoRefusesAnEmptyRunCount) {
  for (const char* runs : {"0", "-2"}) {
    const Result r = run_cli_stdout(std::string("demo --json --scenario fc132 --runs ") + runs);
    EXPECT_EQ(r.exit_code, 2) << runs << r.out;  // a refusal (a crash reads as -1)
  }
}

TEST(Cli, DemoRunsAndPrintsJson) {
  const Result r = run_cli_stdout("demo --json --seed 3 --runs 2 --scenario fc132");
  ASSERT_EQ(r.exit_code, 0);
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("fc132"));
  for (const char* m : {"lsq", "lsq-omega", "pdr", "seed-kf", "seed-pf", "best"}) {
    ASSERT_TRUE(j["fc132"].contains(m)) << m;
    for (const char* k : {"n", "mean_m", "std_m", "p75_m", "iqr_m", "compute_us_per_update"}) {
      EXPECT_TRUE(j["fc132"][m].contains(k)) << m << " " << k;
    }
  }
  EXPECT_TRUE(j["fc132"]["best"].contains("config"));
  // The fusion gain: best's p75 over the better of dead reckoning alone and the radio alone.
  ASSERT_TRUE(j["fc132"]["best"].contains("fusion_gain"));
  const double single =
      std::min(j["fc132"]["pdr"]["p75_m"].get<double>(), j["fc132"]["lsq"]["p75_m"].get<double>());
  EXPECT_NEAR(j["fc132"]["best"]["fusion_gain"].get<double>(), j["fc132"]["best"]["p75_m"].get<double>() / single,
              1e-9);
  // The seed's protocol: each run scored over its first 200 estimates, so at most 2 x 200
  // errors; the whole walk (about 200 s) has more for every method that publishes per step.
  for (const char* m : {"pdr", "seed-kf", "seed-pf", "best"}) {
    const auto& first = j["fc132"][m]["seed_protocol"];
    EXPECT_EQ(first["measurements_per_run"].get<int>(), 200) << m;
    EXPECT_EQ(first["n"].get<int>(), 400) << m;
    EXPECT_GT(j["fc132"][m]["n"].get<int>(), 400) << m;
    EXPECT_LE(first["run_mean_min_m"].get<double>(), first["mean_m"].get<double>()) << m;
    EXPECT_GE(first["run_mean_max_m"].get<double>(), first["mean_m"].get<double>()) << m;
  }
  // Same seed, same numbers (timings aside).
  auto again =
      nlohmann::json::parse(run_cli_stdout("demo --json --seed 3 --runs 2 --scenario fc132").out);
  for (auto* doc : {&j, &again}) {
    for (auto& [method, stats] : (*doc)["fc132"].items()) stats.erase("compute_us_per_update");
  }
  EXPECT_EQ(j, again);
}

}  // namespace

namespace {

TEST(Cli, DesignButterworthJson) {
  const Result r =
      run_cli_stdout("design butterworth --order 4 --cutoff-hz 3 --rate-hz 128 --prewarp --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["b"].size(), 5u);
  ASSERT_EQ(j["a"].size(), 5u);
  EXPECT_EQ(j["a"][0].get<double>(), 1.0);
  // scipy.signal.butter(4, 3, fs=128), from the project's baselines.
  EXPECT_NEAR(j["b"][0].get<double>(), 2.441956529838e-05, 1e-15);
  EXPECT_NEAR(j["a"][1].get<double>(), -3.615352702016, 1e-11);
  ASSERT_EQ(j["sos"].size(), 2u);
  ASSERT_EQ(j["sos"][0].size(), 6u);
  EXPECT_EQ(j["sos"][0][3].get<double>(), 1.0);
  EXPECT_EQ(run_cli("design butterworth --order 4 --cutoff-hz 70 --rate-hz 128").exit_code, 2);
  EXPECT_EQ(run_cli("design butterworth --order 0 --cutoff-hz 3 --rate-hz 128").exit_code, 2);
}

std::string synthetic_walk_csv(int seconds, double cadence_hz, double amplitude, bool with_q) {
  std::string csv =
      with_q ? "t_s,ax_mps2,ay_mps2,az_mps2,qw,qx,qy,qz\n" : "t_s,ax_mps2,ay_mps2,az_mps2\n";
  char line[160];
  for (int k = 0; k < seconds * 100; ++k) {
    const double t = k / 100.0;
    const double a = 9.80665 + amplitude * std::sin(2 * M_PI * cadence_hz * t);
    if (with_q) {
      std::snprintf(line, sizeof line, "%.3f,0,0,%.6f,1,0,0,0\n", t, a);
    } else {
      std::snprintf(line, sizeof line, "%.3f,0.1,0,%.6f\n", t, a);
    }
    csv += line;
  }
  return csv;
}

TEST(Cli, StepsJsonOnSyntheticWalks) {
  for (bool with_q : {false, true}) {
    const std::string p =
        write_temp(with_q ? "walk_q.csv" : "walk.csv", synthetic_walk_csv(20, 1.8, 3.0, with_q));
    const Result r = run_cli_stdout("steps --input " + p + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["steps"].get<int>(), 36, 1);
    EXPECT_EQ(j["step_times_s"].size(), j["steps"].get<std::size_t>());
    EXPECT_EQ(j["signal"], with_q ? "vertical" : "magnitude");
  }
}

TEST(Cli, CalibrateWeinbergRecoversTheStride) {
  const std::string p = write_temp("walk_w.csv", synthetic_walk_csv(20, 1.8, 3.0, true));
  const Result steps = run_cli_stdout("steps --input " + p + " --json");
  const int n = nlohmann::json::parse(steps.out)["steps"].get<int>();
  const Result r = run_cli_stdout("calibrate weinberg --input " + p + " --distance-m 25 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // Every step has swing 6 m/s^2, so kappa = (25 / n) / 6^(1/4).
  EXPECT_NEAR(nlohmann::json::parse(r.out)["kappa"].get<double>(), 25.0 / n / std::pow(6.0, 0.25),
              0.01);
  EXPECT_FALSE(nlohmann::json::parse(r.out).contains("step_scale_init_sigma"));  // one walk: no spread
  EXPECT_EQ(run_cli("calibrate weinberg --input " + p).exit_code, 2);
  EXPECT_EQ(run_cli("calibrate weinberg --input " + p + " --distance-m -3").exit_code, 2);
  // The same walk said to be 25 m and 30 m long: kappas 20 % apart, pooled with best's prior
  // (0.15, one degree of freedom) into the step-scale spread of decision 0018.
  const Result two = run_cli_stdout("calibrate weinberg --input " + p + " --distance-m 25 --input " + p +
                                    " --distance-m 30 --json");
  ASSERT_EQ(two.exit_code, 0) << two.out;
  const auto j = nlohmann::json::parse(two.out);
  const double k1 = j["walks"][0]["kappa"].get<double>(), k2 = j["walks"][1]["kappa"].get<double>();
  EXPECT_NEAR(k2 / k1, 30.0 / 25.0, 0.01);
  const double mean = (k1 + k2) / 2;
  const double ss = ((k1 - mean) * (k1 - mean) + (k2 - mean) * (k2 - mean)) / (mean * mean);
  EXPECT_NEAR(j["step_scale_init_sigma"].get<double>(), std::sqrt((0.15 * 0.15 + ss) / 2), 1e-4);
}

TEST(Cli, CalibrateAccelAndGyroJson) {
  // Six static poses of 2 s with 0.5 s of shaking between them; the sensor has bias
  // (0.2, -0.1, 0.3) m/s^2 and scale errors (1.02, 0.98, 1.01).
  const double g = 9.80665;
  const double poses[6][3] = {{g, 0, 0}, {-g, 0, 0}, {0, g, 0}, {0, -g, 0}, {0, 0, g}, {0, 0, -g}};
  std::string acc = "t_s,ax_mps2,ay_mps2,az_mps2\n";
  std::string gyr = "t_s,gx_rps,gy_rps,gz_rps\n";
  char line[128];
  int k = 0;
  for (const auto& p : poses) {
    for (int i = 0; i < 250; ++i, ++k) {
      const double shake = i >= 200 ? 3.0 * std::sin(i * 0.9) : 0.0;
      const double noise = 0.01 * std::sin(k * 12.9898);
      std::snprintf(line, sizeof line, "%.2f,%.6f,%.6f,%.6f\n", k / 100.0,
                    1.02 * (p[0] + shake) + 0.2 + noise, 0.98 * (p[1] - shake) - 0.1 - noise,
                    1.01 * (p[2] + shake) + 0.3 + noise);
      acc += line;
      std::snprintf(line, sizeof line, "%.2f,%.6f,%.6f,%.6f\n", k / 100.0,
                    0.01 + (i >= 200 ? shake : 0) + noise * 0.1, -0.02 + noise * 0.1,
                    0.005 - noise * 0.1);
      gyr += line;
    }
  }
  const std::string a = write_temp("accel.csv", acc);
  const Result r = run_cli_stdout("calibrate accel --input " + a + " --method six-pose --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["bias_mps2"][0].get<double>(), 0.2, 0.01);
  EXPECT_NEAR(j["bias_mps2"][2].get<double>(), 0.3, 0.01);
  EXPECT_NEAR(j["scale"][0].get<double>(), 1 / 1.02, 1e-3);
  EXPECT_NEAR(j["scale"][1].get<double>(), 1 / 0.98, 1e-3);
  EXPECT_LT(j["after"]["rmse_mps2"].get<double>(), j["before"]["rmse_mps2"].get<double>());
  EXPECT_TRUE(j["before"].contains("p75_mps2"));
  EXPECT_EQ(j["poses"].get<int>(), 6);

  const std::string gp = write_temp("gyro.csv", gyr);
  const Result rg = run_cli_stdout("calibrate gyro --input " + gp + " --json");
  ASSERT_EQ(rg.exit_code, 0) << rg.out;
  const auto jg = nlohmann::json::parse(rg.out);
  EXPECT_NEAR(jg["bias_rps"][0].get<double>(), 0.01, 1e-3);
  EXPECT_NEAR(jg["bias_rps"][1].get<double>(), -0.02, 1e-3);
  // A log with too few poses for the requested fit, and a malformed one.
  EXPECT_EQ(run_cli("calibrate accel --input " + gp).exit_code, 2);
  const std::string bad = write_temp("bad_accel.csv", "t_s,ax_mps2,ay_mps2,az_mps2\n0,1,2\n");
  const Result rb = run_cli("calibrate accel --input " + bad);
  EXPECT_EQ(rb.exit_code, 2);
  EXPECT_NE(rb.out.find(bad + ":2:"), std::string::npos) << rb.out;
}

TEST(Cli, StepsRejectsBadLogs) {
  const std::string nav =
      write_temp("bad.log", "33 0.9\n1533316797050 -0.9 1.6 8.8\n1533316797060 x 1 2\n");
  const Result r = run_cli("steps --input " + nav + " --format navigine");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(nav + ":3:"), std::string::npos) << r.out;
  const std::string empty = write_temp("empty.log", "");
  EXPECT_EQ(run_cli("steps --input " + empty + " --format navigine").exit_code, 2);
  const std::string nanrow =
      write_temp("nan_walk.csv", "t_s,ax_mps2,ay_mps2,az_mps2\n0,0,0,9.8\n0.01,nan,0,9.8\n");
  EXPECT_EQ(run_cli("steps --input " + nanrow).exit_code, 2);
  const std::string back =
      write_temp("back.csv", "t_s,ax_mps2,ay_mps2,az_mps2\n1,0,0,9.8\n0.5,0,0,9.8\n");
  const Result rb = run_cli("steps --input " + back);
  EXPECT_EQ(rb.exit_code, 2);
  EXPECT_NE(rb.out.find("time goes backwards"), std::string::npos);
}

}  // namespace

TEST(Cli, EveryImporterOutputIsReadBackByRun) {
  // Each importer on its public dataset, twice into the same (existing) folder; every log it
  // writes is then replayed by `run` with the site it wrote (or, for the inertial-only
  // formats, a one-beacon placeholder site and --mode pdr).
  namespace fs = std::filesystem;
  INDOORFUSE_REQUIRE_DATA(indoorfuse::test::data_dir());
  const std::string data = indoorfuse::test::data_dir();
  const struct {
    const char* format;
    const char* folder;
  } cases[] = {{"navigine-steps", "navigine-pedometer-logs"}, {"oxford-steps", "oxford-step-counter"},
               {"mpu6050-calib", "mpu6050-imu-calibration"},  {"xio-fusion", "xio-fusion-sample"},
               {"ilc2020", "ilc2020-sample"},                 {"ipin2023", "ipin2023-track3/logfiles"},
               {"kolakowski", "kolakowski-ble-rss-flat"},     {"position-annotated", "position-annotated-ble-rssi"},
               {"uji-ble", "uji-ble-rss"}};
  const std::string placeholder = write_temp("placeholder.site.json", R"({"beacons": [{"id": "none", "x_m": 0, "y_m": 0}]})");
  int replayed = 0;
  for (const auto& c : cases) {
    const std::string input = data + "/" + c.folder;
    if (!fs::exists(input)) {
      std::printf("DATA MISSING: %s (importer %s not checked)\n", input.c_str(), c.format);
      continue;
    }
    const std::string out = indoorfuse::test::temp_dir() + "rt_" + c.format + "/";
    fs::remove_all(out);
    for (int pass = 0; pass < 2; ++pass) {  // the second pass finds the folder there
      const Result imp = run_cli(std::string("import ") + c.format + " --input " + input + " --out " + out);
      ASSERT_EQ(imp.exit_code, 0) << c.format << " pass " << pass << "\n" << imp.out;
    }
    int logs = 0;
    for (const auto& entry : fs::directory_iterator(out)) {
      const std::string path = entry.path().string();
      if (entry.path().extension() != ".log") continue;
      ++logs;
      const std::string site = path.substr(0, path.size() - 4) + ".site.json";
      const bool has_site = fs::exists(site);
      const Result r = run_cli_stdout("run --site " + (has_site ? site : placeholder) + " --log " + path +
                                      " --mode " + (has_site ? "lsq" : "pdr") + " --json");
      EXPECT_EQ(r.exit_code, 0) << c.format << ": " << path << "\n" << r.out.substr(0, 400);
      ++replayed;
    }
    EXPECT_GT(logs, 0) << c.format << " wrote no event log into " << out;
  }
  std::printf("%d imported logs replayed\n", replayed);
}

TEST(Cli, BenchAccuracyScoresAnRssTableFolderAndNamesWhatItCannot) {
  // A data folder holding a user's own RSS table (wide form, truth, a calibrated beacon list)
  // and a folder no importer reads: the first is scored, the second named.
  namespace fs = std::filesystem;
  const std::string d = indoorfuse::test::temp_dir() + "cli_acc";
  fs::remove_all(d);
  fs::create_directories(d + "/my-office");
  fs::create_directories(d + "/notes");
  std::ofstream(d + "/notes/readme.txt") << "nothing to import\n";
  std::ofstream(d + "/my-office/beacons.csv") << "beacon_id,x_m,y_m,rssi_at_1m_dbm,path_loss_exponent\n"
                                                 "A,0,0,-59,2\nB,10,0,-59,2\nC,0,10,-59,2\nD,10,10,-59,2\n";
  {
    std::ofstream t(d + "/my-office/walk.csv");
    t << "t_s,x_m,y_m,A,B,C,D\n";
    const double bx[] = {0, 10, 0, 10}, by[] = {0, 0, 10, 10};
    for (int k = 0; k < 30; ++k) {
      const double x = 2 + 0.2 * k, y = 3 + 0.1 * k;
      t << k << "," << x << "," << y;
      for (int b = 0; b < 4; ++b) t << "," << -59 - 20 * std::log10(std::hypot(x - bx[b], y - by[b]));
      t << "\n";
    }
  }
  const Result text = run_cli("bench accuracy --data " + d);
  EXPECT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("notes: no importer recognises it"), std::string::npos) << text.out;
  const auto rows = nlohmann::json::parse(run_cli_stdout("bench accuracy --data " + d + " --json").out);
  int mine = 0;
  for (const auto& r : rows) {
    if (r["dataset"] != "my-office") continue;
    ++mine;
    // Exact RSSI; what is left is the EWMA's lag (eta 0.2, four windows at 0.22 m per window).
    // 0.75 m here; the bound is 25 % above it.
    if (r["metric"] == "LSQ mean error") EXPECT_LT(r["value"].get<double>(), 0.94);
  }
  EXPECT_EQ(mine, 6);
  // --best-config: the same rows, each protocol naming the config; the engine's (best) figures
  // move with it, the trilaterator's do not. A config the engine refuses stops the run.
  const std::string weak = write_temp("acc_weak_radio.json", R"({"rssi": {"sigma_scale": 6}})");
  const auto ablated =
      nlohmann::json::parse(run_cli_stdout("bench accuracy --data " + d + " --json --best-config " + weak).out);
  ASSERT_EQ(ablated.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(ablated[k]["protocol"], rows[k]["protocol"].get<std::string>() + " [best: " + weak + "]");
    if (rows[k]["dataset"] != "my-office") continue;
    const std::string metric = rows[k]["metric"];
    if (metric.rfind("LSQ", 0) == 0) EXPECT_EQ(ablated[k]["value"], rows[k]["value"]) << metric;
    if (metric == "engine (best, no IMU) mean error") EXPECT_NE(ablated[k]["value"], rows[k]["value"]);
  }
  const std::string bad = write_temp("acc_bad.json", R"({"rssi": {"sigma_scale": -1}})");
  const Result refused = run_cli("bench accuracy --data " + d + " --best-config " + bad);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.out.find("sigma_scale"), std::string::npos) << refused.out;
}

TEST(Cli, ImportRssDatasetThenReplayIt) {
  // Fixed receivers and a moving tag: import, then replay the imported log and site.
  namespace fs = std::filesystem;
  const std::string d = indoorfuse::test::temp_dir() + "cli_pa";
  fs::remove_all(d);
  fs::create_directories(d + "/cnf");
  fs::create_directories(d + "/trk");
  std::ofstream(d + "/cnf/x.dev")
      << "Dongles:{\"aa\": [[0.0, 0.0, 1.8], 1, \"r1\"], \"bb\": [[8.0, 0.0, 1.8], 2, \"r2\"], "
         "\"cc\": [[0.0, 8.0, 1.8], 3, \"r3\"]}\n";
  {
    std::ofstream t(d + "/trk/walk.mbd");
    for (int k = 0; k < 60; ++k) {
      const double x = 1 + 0.1 * k, y = 2.0, ts = 100 + 0.25 * k;
      const char* rx[] = {"aa", "bb", "cc"};
      const double ax[] = {0, 8, 0}, ay[] = {0, 0, 8};
      const int i = k % 3;
      const double rssi = -59 - 20 * std::log10(std::hypot(x - ax[i], y - ay[i]));
      t << ts << "," << rx[i] << ",ee," << std::lround(rssi) << "," << x << "," << y
        << ",1.8,1,0,0,0,1,0,0,0,1\n";
    }
  }
  const std::string out = indoorfuse::test::temp_dir() + "cli_pa_out";
  fs::remove_all(out);  // the importer makes the output folder
  const Result imp = run_cli("import position-annotated --input " + d + " --out " + out +
                             "/walk.log --site-out " + out + "/walk.site.json");
  ASSERT_EQ(imp.exit_code, 0) << imp.out;
  const Result r = run_cli_stdout("run --site " + out + "/walk.site.json --log " + out +
                                  "/walk.log --mode pf --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["n"].get<int>(), 0);
  // The receivers drive it: 1.59 m here; the bound, 23 % above that, is under the 1.97 m of a
  // fixed guess at the receivers' centroid (exact RSSI, but a 15 s walk from the first fix).
  EXPECT_LT(j["mean_m"].get<double>(), 1.95);
  // Malformed input: exit 2 naming file and line.
  std::ofstream(d + "/trk/walk.mbd", std::ios::app) << "101.0,aa,ee\n";
  const Result bad =
      run_cli("import position-annotated --input " + d + " --out " + out + "/bad.log");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("walk.mbd:61:"), std::string::npos) << bad.out;
}

TEST(Cli, BenchAccuracyGoesOnPastABrokenDataset) {
  // One good dataset and one malformed one: the good one's rows are printed, the broken one is
  // named with file:line on stderr, and the exit status says something was skipped.
  namespace fs = std::filesystem;
  const std::string d = indoorfuse::test::temp_dir() + "cli_acc";
  fs::remove_all(d);
  fs::create_directories(d + "/ng-ble-rss-distance");
  fs::create_directories(d + "/uji-ble-rss/rss");
  fs::create_directories(d + "/uji-ble-rss/dep");
  {
    std::ofstream t(d + "/ng-ble-rss-distance/t.csv");
    t << "device,elapsed,rss,dist\n";
    for (int k = 1; k <= 20; ++k)
      t << "a," << k << "," << -59 - 20 * std::log10(0.5 * k) + (k % 3 - 1) << "," << 50 * k
        << "\n";
  }
  std::ofstream(d + "/uji-ble-rss/dep/lib.csv") << "id,x,y\n1,0,0\n";
  std::ofstream(d + "/uji-ble-rss/rss/lib_rss.csv") << "-70\nnope\n";
  std::ofstream(d + "/uji-ble-rss/rss/lib_crd.csv") << "1,1\n2,2\n";
  std::ofstream(d + "/uji-ble-rss/rss/lib_ids.csv") << "12200101\n12200102\n";
  const Result r = run_cli("bench accuracy --data " + d);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("| ng-ble-rss-distance |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lib_rss.csv:2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("DATA MISSING"), std::string::npos);  // the datasets not present at all
}

TEST(Cli, BenchAccuracyWithNoDatasetFailsAndKeepsItsOutFile) {
  const std::string d = indoorfuse::test::temp_dir() + "cli_acc_empty";
  std::filesystem::create_directories(d);
  const std::string out = d + "/accuracy.md";
  std::ofstream(out) << "kept\n";
  const Result r = run_cli("bench accuracy --data " + d + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no dataset could be run"), std::string::npos) << r.out;
  std::ifstream in(out);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "kept");
}

namespace report_tests {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(Cli, ReportRefusesBadInputAndWritesNothing) {
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string site = data + "golden.site.json", log = data + "golden.log";
  const std::string out = indoorfuse::test::temp_dir() + "report_bad.html";
  std::filesystem::remove(out);
  // One label per track.
  Result r = run_cli("report --site " + site + " --log " + log + " --track " + data + "golden.lsq.track.csv --label a --label b --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("one --label per --track"), std::string::npos) << r.out;
  // A track that does not exist, a malformed one.
  r = run_cli("report --site " + site + " --log " + log + " --track " + data + "no-such.csv --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  const std::string bad = write_temp("bad_track.csv", "t_s,x_m,y_m\n1.0,2.0\n");
  r = run_cli("report --site " + site + " --log " + log + " --track " + bad + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("bad_track.csv:2"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
  // --out may not be an input.
  const std::string keep = indoorfuse::test::temp_dir() + "report_keep.csv";
  std::filesystem::copy_file(data + "golden.lsq.track.csv", keep, std::filesystem::copy_options::overwrite_existing);
  r = run_cli("report --site " + site + " --log " + log + " --track " + keep + " --out " + keep);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(read_all(keep), read_all(data + "golden.lsq.track.csv"));
  // An unknown mode is a usage error.
  r = run_cli("report --site " + site + " --log " + log + " --mode fastest --out " + out);
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, ReportTableHoldsTheNumbersOfRunJson) {
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string site = data + "golden.site.json", log = data + "golden.log";
  const std::string out = indoorfuse::test::temp_dir() + "report_table.html";
  const Result j = run_cli_stdout("run --site " + site + " --log " + log + " --mode pdr --json");
  ASSERT_EQ(j.exit_code, 0);
  const nlohmann::json stats = nlohmann::json::parse(j.out);
  const Result r = run_cli("report --site " + site + " --log " + log + " --mode pdr --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string html = read_all(out);
  char row[256];
  std::snprintf(row, sizeof row, "<tr><td>pdr</td><td>%d</td><td>%.3f</td><td>%.3f</td><td>%.3f</td><td>%.3f</td><td>%.3f</td><td>%.3f</td></tr>",
                stats["n"].get<int>(), stats["mean_m"].get<double>(), stats["std_m"].get<double>(),
                stats["p50_m"].get<double>(), stats["p75_m"].get<double>(), stats["p90_m"].get<double>(),
                stats["max_m"].get<double>());
  EXPECT_NE(html.find(row), std::string::npos) << row;
  // Self-contained: nothing fetched from elsewhere.
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg"));
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
}

TEST(Cli, ReportEscapesBeaconIdsAndLabels) {
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string site = write_temp("report_site.json", R"({"beacons": [
    {"id": "<b>&1", "x_m": 0, "y_m": 0}, {"id": "b\"2", "x_m": 4, "y_m": 0}, {"id": "b3", "x_m": 2, "y_m": 4}]})");
  const std::string log = write_temp("report.log", "# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n0,truth_pos,0,0,,\n2,truth_pos,2,2,,\n");
  const std::string track = write_temp("report_track.csv", "t_s,x_m,y_m,status\n0.5,0.4,0.6,ok\n1.5,1.4,1.6,ok\n");
  const std::string out = indoorfuse::test::temp_dir() + "report_escape.html";
  const Result r = run_cli("report --site " + site + " --log " + log + " --track " + track + " --label '</script><i>x' --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string html = read_all(out);
  EXPECT_EQ(html.find("<b>&1"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;&amp;1"), std::string::npos);
  EXPECT_EQ(html.find("</script><i>"), std::string::npos);  // neither in the markup nor in the data
}

}  // namespace report_tests

TEST(Cli, SiteCompilesToAnImageTheInspectorReadsBack) {
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string bin = indoorfuse::test::temp_dir() + "site.bin";
  std::filesystem::remove(bin);
  const std::string cfg = write_temp("site_engine.json", R"({"mode": "pf", "pf": {"particles": 1500, "seed": 9}})");
  Result r = run_cli("site --compile " + data + "golden.site.json --config " + cfg + " --out " + bin);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_cli_stdout("site --inspect " + bin + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  std::ifstream site_in(data + "golden.site.json");
  const nlohmann::json site = nlohmann::json::parse(site_in);
  // The whole engine config comes back: the same JSON as `config --print` of the same file.
  const Result printed = run_cli_stdout("config --print --config " + cfg);
  ASSERT_EQ(printed.exit_code, 0) << printed.out;
  EXPECT_EQ(j["config"], nlohmann::json::parse(printed.out));
  EXPECT_EQ(j["config"]["pf"]["particles"], 1500);
  ASSERT_EQ(j["beacons"].size(), site["beacons"].size());
  for (std::size_t i = 0; i < site["beacons"].size(); ++i) {
    EXPECT_EQ(j["beacons"][i]["id"], site["beacons"][i]["id"]);
    EXPECT_NEAR(j["beacons"][i]["x_m"].get<double>(), site["beacons"][i]["x_m"].get<double>(), 1e-6);
  }
  // A damaged image is refused.
  std::fstream f(bin, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(50);
  f.put('\x7f');
  f.close();
  r = run_cli("site --inspect " + bin);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("not a valid site image"), std::string::npos) << r.out;
  // An id longer than the image holds.
  const std::string long_id = write_temp("site_long.json", R"({"beacons": [{"id": "0123456789012345678901234567890123456789x", "x_m": 0, "y_m": 0},
    {"id": "b", "x_m": 1, "y_m": 0}, {"id": "c", "x_m": 0, "y_m": 1}]})");
  r = run_cli("site --compile " + long_id + " --out " + bin + ".2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("longer than 39 bytes"), std::string::npos) << r.out;
}

namespace {
/// `site --compile` of the site text `json` (written as NAME.json), then `site --inspect --json`
/// of the image: what the receiver would read.
nlohmann::json compiled_and_inspected(const std::string& name, const std::string& json) {
  const std::string site = write_temp(name + ".json", json);
  const std::string bin = indoorfuse::test::temp_dir() + name + ".bin";
  std::filesystem::remove(bin);
  Result r = run_cli("site --compile " + site + " --out " + bin);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  r = run_cli_stdout("site --inspect " + bin + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
}
}  // namespace

TEST(Cli, AMultiFloorSiteCompilesWithItsBeaconsFloors) {
  const nlohmann::json j = compiled_and_inspected("floors_site", R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0},
    {"id": "b", "x_m": 4, "y_m": 0, "floor": 1}, {"id": "c", "x_m": 0, "y_m": 4, "floor": -1}]})");
  ASSERT_EQ(j["beacons"].size(), 3u);
  EXPECT_EQ(j["beacons"][0]["floor"], 0);
  EXPECT_EQ(j["beacons"][1]["floor"], 1);
  EXPECT_EQ(j["beacons"][2]["floor"], -1);
}

TEST(Cli, ASiteWhoseBeaconsDeclareTheirPositionPriorsCompilesWithThem) {
  // Decision 0019's per-beacon prior reaches the receiver: "b" was placed from a floor plan, "c"
  // was taped; "a" says nothing (the config's prior).
  const nlohmann::json j = compiled_and_inspected("priors_site", R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0},
    {"id": "b", "x_m": 4, "y_m": 0, "position_sigma_m": 6}, {"id": "c", "x_m": 0, "y_m": 4, "position_sigma_m": 0}]})");
  ASSERT_EQ(j["beacons"].size(), 3u);
  EXPECT_FALSE(j["beacons"][0].contains("position_sigma_m"));
  EXPECT_EQ(j["beacons"][1]["position_sigma_m"], 6.0);
  EXPECT_EQ(j["beacons"][2]["position_sigma_m"], 0.0);
}

TEST(Cli, BenchSpeedReportsMrptBothWaysOrNeither) {
  // The MRPT comparison is there in both numerics (as shipped, and MRPT's framework with
  // indoorfuse's numerics) when the build found libmrpt-dev, and null in both without it.
  const Result r =
      run_cli_stdout("bench speed --json --particles 500 --steps 20 --repetitions 1 --replay-minutes 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j.at("pf_ns_per_particle").get<double>(), 0);
  // The tight step, per extra beacon, the end-to-end replay and the long replay's peak memory
  // (a child `run`, here on a 2-minute walk; the documented figure is an hour's).
  EXPECT_GT(j.at("best_ns_per_particle").get<double>(), 0);
  EXPECT_TRUE(j.at("best_ns_per_particle_per_beacon").is_number());
  EXPECT_GT(j.at("replay_x_realtime").at("best").get<double>(), 0);
  EXPECT_GT(j.at("replay_x_realtime").at("seed-pf").get<double>(), 0);
  EXPECT_GT(j.at("replay_peak_rss_mib").get<double>(), 0);
  EXPECT_EQ(j.at("replay_peak_rss_log_minutes").get<double>(), 2.0);
  EXPECT_EQ(run_cli("bench speed --replay-minutes -1").exit_code, 2);
  for (const char* key : {"mrpt_ns_per_particle", "mrpt_ratio", "mrpt_same_numerics_ns_per_particle",
                          "mrpt_same_numerics_ratio"}) {
    ASSERT_TRUE(j.contains(key)) << key;
  }
  const bool built = !j["mrpt_ns_per_particle"].is_null();
  EXPECT_EQ(!j["mrpt_same_numerics_ns_per_particle"].is_null(), built);
  if (built) {
    EXPECT_GT(j["mrpt_ns_per_particle"].get<double>(), 0);
    EXPECT_GT(j["mrpt_same_numerics_ns_per_particle"].get<double>(), 0);
  } else {
    std::printf("MRPT not in this build: the comparison is null (make bench-deps installs it)\n");
  }
}

#if defined(__SANITIZE_ADDRESS__)
#define INDOORFUSE_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define INDOORFUSE_TEST_ASAN 1
#endif
#endif

TEST(Cli, RunReplaysALogInMemoryThatDoesNotGrowWithIt) {
  // `run` streams the log (a scan, then the replay as it reads): the peak resident memory of
  // `run --mode best` on a 20-minute walk (23 MB of log) is within 4 MiB of a 2-minute walk's.
  // Loading the whole log, as `run` did, cost about 2.5 bytes of memory per byte of log (some
  // 50 MiB more for the longer walk).
#ifdef INDOORFUSE_TEST_ASAN
  GTEST_SKIP() << "SKIPPED UNDER ASAN: its allocator keeps freed memory in quarantine, so the "
                  "resident memory follows what was allocated, not what is live (the release "
                  "build runs this test)";
#endif
  double peak[2] = {0, 0};
  const char* minutes[2] = {"2", "20"};
  for (int k = 0; k < 2; ++k) {
    const Result r = run_cli_stdout(std::string("bench speed --json --particles 100 --steps 2 --repetitions 1 ") +
                                    "--replay-minutes " + minutes[k]);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.at("replay_peak_rss_mib").is_number()) << r.out;
    peak[k] = j["replay_peak_rss_mib"].get<double>();
    if (k == 1) EXPECT_GT(j.at("replay_peak_rss_log_mib").get<double>(), 15.0);
  }
  EXPECT_LT(peak[1], peak[0] + 4.0) << "2 min: " << peak[0] << " MiB, 20 min: " << peak[1] << " MiB";
}

TEST(Cli, RunTakesAMillionParticlesOnTheHostAndRefusesMore) {
  // The replay sizes its particle storage at run time: a million particles (20 MB) track the
  // golden walk as 5000 do (0.64 m mean from the truth start); one more is refused by name.
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string args = "run --site " + data + "golden.site.json --log " + data +
                           "golden.log --mode best --start truth --json --particles ";
  const Result big = run_cli_stdout(args + "1000000");
  ASSERT_EQ(big.exit_code, 0) << big.out;
  const auto j = nlohmann::json::parse(big.out);
  EXPECT_EQ(j["config"]["pf"]["particles"].get<int>(), 1000000);
  const auto small = nlohmann::json::parse(run_cli_stdout(args + "5000").out);
  EXPECT_NEAR(j["mean_m"].get<double>(), small["mean_m"].get<double>(), 0.1);  // 0.648 vs 0.644 m
  const Result over = run_cli(args + "1000001");
  EXPECT_EQ(over.exit_code, 2) << over.out;
  EXPECT_NE(over.out.find("--particles must be 1..1000000"), std::string::npos) << over.out;
}

TEST(Cli, RunReportsTheRoomsOfASiteWithRooms) {
  // The multi-room walk (two rooms joined by a door): run --json scores the published room
  // against the truth's room, and the tracker keeps best's room from flapping more than the
  // point estimate's room does.
  const std::string dir = indoorfuse::test::temp_dir() + "rooms_";
  const Result sim =
      run_cli("simulate --scenario multi-room --seed 3 --out " + dir + "walk.log --site-out " + dir + "walk.site.json");
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  const Result r = run_cli_stdout("run --site " + dir + "walk.site.json --log " + dir + "walk.log --mode best --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("rooms")) << r.out;
  const nlohmann::json& rooms = j["rooms"];
  EXPECT_GT(rooms["scored"].get<int>(), 50);
  EXPECT_GT(rooms["accuracy_pct"].get<double>(), 70.0);
  EXPECT_GT(rooms["truth_changes_per_min"].get<double>(), 1.0);  // the walk goes through the door
  EXPECT_LE(rooms["flaps_per_min"].get<double>(), rooms["point_estimate_flaps_per_min"].get<double>());
  // The same walk on the site without its rooms: no rooms key.
  std::ifstream site_in(dir + "walk.site.json");
  nlohmann::json site = nlohmann::json::parse(site_in);
  ASSERT_TRUE(site.contains("rooms"));
  site.erase("rooms");
  const std::string bare = write_temp("rooms_bare.site.json", site.dump());
  const Result plain = run_cli_stdout("run --site " + bare + " --log " + dir + "walk.log --mode best --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  EXPECT_FALSE(nlohmann::json::parse(plain.out).contains("rooms"));
}

TEST(Cli, RunReportsTheFloorsOfAMultiFloorWalk) {
  // two-floor (stairs, a barometer, beacons on both floors): run --json scores the published
  // floor against the truth's, the text output says it, and the track has a floor column.
  const std::string dir = indoorfuse::test::temp_dir() + "floors_";
  const Result sim =
      run_cli("simulate --scenario two-floor --seed 3 --out " + dir + "walk.log --site-out " + dir + "walk.site.json");
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  const std::string run = "run --site " + dir + "walk.site.json --log " + dir + "walk.log --mode best";
  const Result r = run_cli_stdout(run + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("floors")) << r.out;
  EXPECT_GT(j["floors"]["scored"].get<int>(), 100);
  EXPECT_GT(j["floors"]["accuracy_pct"].get<double>(), 85.0);
  EXPECT_GT(j["floors"]["truth_changes_per_min"].get<double>(), 1.0);
  EXPECT_GT(j["floors"]["strongest_beacon_accuracy_pct"].get<double>(), 50.0);
  std::filesystem::remove(dir + "track.csv");
  const Result text = run_cli(run + " --out " + dir + "track.csv");
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("floors: "), std::string::npos) << text.out;
  std::ifstream track(dir + "track.csv");
  std::string header;
  std::getline(track, header);
  EXPECT_NE(header.find(",floor"), std::string::npos) << header;
}

TEST(Cli, AnEspresenseConfigBecomesASiteWithItsRooms) {
  const std::string out = indoorfuse::test::temp_dir() + "espresense.site.json";
  std::filesystem::remove(out);
  const Result r =
      run_cli("site --espresense " + std::string(INDOORFUSE_SOURCE_DIR) + "/examples/serve/config.yaml --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("6 nodes, 2 rooms on 1 floors"), std::string::npos) << r.out;
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["beacons"].size(), 6u);
  ASSERT_EQ(j["rooms"].size(), 2u);
  EXPECT_EQ(j["rooms"][1]["name"], "Room B");
  EXPECT_EQ(j["rooms"][1]["polygon"][1][0].get<double>(), 12.0);
  // Not without --out, and not over its own input.
  EXPECT_NE(run_cli("site --espresense " + out + " --out " + out).exit_code, 0);
  EXPECT_NE(run_cli("site --espresense " + std::string(INDOORFUSE_SOURCE_DIR) + "/examples/serve/config.yaml").exit_code, 0);
}

namespace {

TEST(Cli, RunWeighsASitesRadioMapAndSaysHowItWasBuilt) {
  // The golden site with a small survey: `run --json` names the map it built (fields, readings,
  // the cross-validated bandwidth and prior weight), "use": false runs on the path-loss models
  // alone, and a survey naming a beacon the site lacks is refused with its reason.
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  nlohmann::json site = nlohmann::json::parse(std::ifstream(data + "golden.site.json"));
  nlohmann::json points = nlohmann::json::array();
  for (double x = -0.5; x <= 4.0; x += 1.5) {
    for (double y = -0.5; y <= 5.0; y += 1.1) {
      nlohmann::json rssi = nlohmann::json::object();
      for (const auto& b : site["beacons"]) {
        const double d = std::max(0.5, std::hypot(x - b["x_m"].get<double>(), y - b["y_m"].get<double>()));
        rssi[b["id"].get<std::string>()] = b["rssi_at_1m_dbm"].get<double>() - 16 * std::log10(d) - (x > 2 ? 6 : 0);
      }
      points.push_back({{"x_m", x}, {"y_m", y}, {"rssi", rssi}});
    }
  }
  site["radio_map"] = {{"points", points}};
  const std::string args = " --log " + data + "golden.log --mode best --start truth --json";
  const Result with = run_cli_stdout("run --site " + write_temp("map.site.json", site.dump()) + args);
  ASSERT_EQ(with.exit_code, 0) << with.out;
  const nlohmann::json j = nlohmann::json::parse(with.out);
  ASSERT_TRUE(j.contains("radio_map")) << with.out;
  EXPECT_EQ(j["radio_map"]["fields"].get<int>(), 3);
  EXPECT_EQ(j["radio_map"]["readings"].get<int>(), 3 * static_cast<int>(points.size()));
  EXPECT_GT(j["radio_map"]["bandwidth_m"].get<double>(), 0);
  // The receiver's image carries the same map: its grid, and each beacon's field and spread.
  const nlohmann::json image = compiled_and_inspected("map_site", site.dump());
  ASSERT_TRUE(image.contains("radio_map")) << image.dump();
  EXPECT_EQ(image["radio_map"]["fields"].get<int>(), 3);
  EXPECT_GE(image["radio_map"]["cols"].get<int>(), 2);
  std::set<int> fields;
  for (const auto& b : image["beacons"]) {
    ASSERT_TRUE(b.contains("map_field")) << b.dump();
    fields.insert(b["map_field"].get<int>());
    EXPECT_GT(b["map_sigma_db"].get<double>(), 0);
  }
  EXPECT_EQ(fields, (std::set<int>{0, 1, 2}));
  site["radio_map"]["use"] = false;
  const Result off = run_cli_stdout("run --site " + write_temp("map_off.site.json", site.dump()) + args);
  ASSERT_EQ(off.exit_code, 0) << off.out;
  const nlohmann::json k = nlohmann::json::parse(off.out);
  EXPECT_FALSE(k.contains("radio_map"));
  const Result plain = run_cli_stdout("run --site " + data + "golden.site.json" + args);
  EXPECT_EQ(k["mean_m"], nlohmann::json::parse(plain.out)["mean_m"]);  // the models alone, exactly
  EXPECT_NE(j["mean_m"], k["mean_m"]);                                  // the map was weighed
  site["radio_map"]["points"][0]["rssi"]["node9"] = -70;
  const Result bad = run_cli("run --site " + write_temp("map_bad.site.json", site.dump()) + args);
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("no beacon 'node9'"), std::string::npos) << bad.out;
}

}  // namespace

namespace {

TEST(Cli, SiteSurveyTurnsARecordingWithTruthIntoTheSitesRadioMap) {
  // The golden walk's adverts at its truth become the golden site's survey; `run` then builds
  // and names the map. A log without truth is refused with the reason, and nothing is written.
  const std::string data = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const std::string out = indoorfuse::test::temp_dir() + "cli_surveyed.site.json";
  std::remove(out.c_str());
  const Result made = run_cli("site --survey " + data + "golden.log --site " + data + "golden.site.json --out " + out);
  ASSERT_EQ(made.exit_code, 0) << made.out;
  EXPECT_NE(made.out.find("radio map of 3 beacons"), std::string::npos) << made.out;
  const nlohmann::json site = nlohmann::json::parse(std::ifstream(out));
  ASSERT_TRUE(site.contains("radio_map"));
  EXPECT_GT(site["radio_map"]["points"].size(), 100u);
  const Result r = run_cli_stdout("run --site " + out + " --log " + data + "golden.log --mode best --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["radio_map"]["fields"].get<int>(), 3);
  const std::string bare = write_temp("no_truth.log", "# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n0.5,advert,node1,-60,,\n");
  const std::string refused_out = indoorfuse::test::temp_dir() + "cli_refused.site.json";
  std::remove(refused_out.c_str());
  const Result bad = run_cli("site --survey " + bare + " --site " + data + "golden.site.json --out " + refused_out);
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("no truth_pos events"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(refused_out));
}

}  // namespace
