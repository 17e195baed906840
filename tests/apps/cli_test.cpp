// The indoorfuse CLI as a user scripts it: exit codes, error messages, JSON keys.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct Result {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

Result run_cli(const std::string& args) {
  const std::string cmd = std::string(INDOORFUSE_CLI_PATH) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  Result r;
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) r.out += buf;
  const int status = pipe ? pclose(pipe) : -1;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Result run_cli_stdout(const std::string& args) {
  const std::string cmd = std::string(INDOORFUSE_CLI_PATH) + " " + args + " 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  Result r;
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) r.out += buf;
  const int status = pipe ? pclose(pipe) : -1;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "indoorfuse_cli_" + name;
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

TEST(Cli, TrilaterateJsonStatuses) {
  const std::string site = write_temp("site.json", kSite);
  // t=0 exact ranges to (1, 2); t=1 only two beacons; t=2 collinear beacons; t=3 circles apart.
  const std::string ranges = write_temp("ranges.csv",
                                        "t_s,beacon_id,range_m\n"
                                        "0,b1,2.2360680\n0,b2,3.2015621\n0,b3,2.7060118\n"
                                        "1,b1,1\n1,b2,2\n"
                                        "2,b1,1\n2,c1,1\n2,c2,1.4\n"
                                        "3,b1,0.5\n3,b2,0.5\n3,b3,4\n");
  const Result r = run_cli_stdout("trilaterate --site " + site + " --ranges " + ranges + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 4u);
  EXPECT_EQ(j[0]["status"], "ok");
  EXPECT_NEAR(j[0]["x_m"].get<double>(), 1.0, 1e-4);
  EXPECT_NEAR(j[0]["y_m"].get<double>(), 2.0, 1e-4);
  EXPECT_EQ(j[0]["t_s"], 0.0);
  EXPECT_EQ(j[1]["status"], "too_few_beacons");
  EXPECT_TRUE(j[1]["x_m"].is_null());
  EXPECT_EQ(j[2]["status"], "ill_conditioned");
  EXPECT_EQ(j[3]["status"], "no_intersection");

  const Result omega = run_cli_stdout("trilaterate --site " + site + " --ranges " + ranges +
                                      " --omega 0.5 5 --json");
  EXPECT_EQ(nlohmann::json::parse(omega.out)[0]["status"], "outside_omega");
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

TEST(Cli, DemoRunsAndPrintsJson) {
  const Result r = run_cli_stdout("demo --json --seed 3");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("fc132"));
  EXPECT_GT(j["fc132"]["lsq"]["n"].get<int>(), 100);
  EXPECT_TRUE(j["fc132"]["lsq-omega"].contains("p75_m"));
  // Same seed, same numbers.
  EXPECT_EQ(run_cli_stdout("demo --json --seed 3").out, r.out);
}

}  // namespace
