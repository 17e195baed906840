#include "indoorfuse/imu/butterworth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "indoorfuse/imu/sos_filter.hpp"
#include "test_support.hpp"

namespace indoorfuse::imu {
namespace {

std::vector<std::vector<double>> scipy_design(int order, double fc, double fs, bool prewarp) {
  const std::string cmd = std::string("/usr/bin/python3 ") + INDOORFUSE_SOURCE_DIR +
                          "/tests/oracles/butterworth.py " + std::to_string(order) + " " +
                          std::to_string(fc) + " " + std::to_string(fs) +
                          (prewarp ? " prewarp" : " tustin");
  FILE* pipe = popen(cmd.c_str(), "r");
  std::vector<std::vector<double>> rows;
  char buf[4096];
  while (pipe && fgets(buf, sizeof buf, pipe)) {
    std::istringstream in(buf);
    std::vector<double> row;
    double v;
    while (in >> v) row.push_back(v);
    rows.push_back(row);
  }
  if (pipe) pclose(pipe);
  return rows;
}

ButterworthDesign design(int order, double fc, double fs, bool prewarp) {
  ButterworthConfig cfg;
  cfg.order = order;
  cfg.cutoff_hz = fc;
  cfg.rate_hz = fs;
  cfg.prewarp = prewarp;
  ButterworthDesign d;
  EXPECT_EQ(design_butterworth_lowpass(cfg, &d), Status::kOk);
  return d;
}

TEST(Butterworth, MatchesScipyForManyDesigns) {
  struct Case {
    int order;
    double fc, fs;
  };
  const Case cases[] = {{4, 3, 128}, {1, 5, 100}, {2, 3, 125}, {3, 10, 200},
                        {5, 2, 50},  {6, 1, 100}, {8, 3, 128}, {4, 20, 100}};
  for (const Case& c : cases) {
    for (bool prewarp : {true, false}) {
      const auto ref = scipy_design(c.order, c.fc, c.fs, prewarp);
      ASSERT_EQ(ref.size(), 2u) << "scipy oracle failed (needs Debian python3-scipy)";
      ASSERT_EQ(ref[0].size(), static_cast<std::size_t>(c.order + 1));
      const ButterworthDesign d = design(c.order, c.fc, c.fs, prewarp);
      for (int i = 0; i <= c.order; ++i) {
        EXPECT_NEAR(d.b[i], ref[0][i], 1e-9 * std::max(1.0, std::fabs(ref[0][i])))
            << "b[" << i << "] order " << c.order << " fc " << c.fc << " prewarp " << prewarp;
        EXPECT_NEAR(d.a[i], ref[1][i], 1e-9 * std::max(1.0, std::fabs(ref[1][i])))
            << "a[" << i << "] order " << c.order << " fc " << c.fc << " prewarp " << prewarp;
      }
    }
  }
}

TEST(Butterworth, SeedAppendixCoefficients) {
  // Tustin without pre-warping at fc = 3 Hz, fs = 128 Hz (alpha = 0.147262155637); values
  // from scipy 1.10.1 as listed in the project's baselines.
  const ButterworthDesign d = design(4, 3, 128, false);
  const double b[] = {2.425188836585e-05, 9.700755346341e-05, 1.455113301951e-04,
                      9.700755346341e-05, 2.425188836585e-05};
  const double a[] = {1, -3.616044980145, 4.920135751562, -2.984475014208, 6.807722730051e-01};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(d.b[i], b[i], 1e-15);
    EXPECT_NEAR(d.a[i], a[i], 1e-11);
  }
}

TEST(Butterworth, MinusThreeDecibelsAtTheCutoff) {
  for (int order : {1, 2, 4, 7}) {
    const ButterworthDesign warped = design(order, 3, 128, true);
    EXPECT_NEAR(magnitude_response(warped, 3, 128), 1 / std::sqrt(2.0), 1e-12);
    // Without pre-warping the -3 dB point moves to (fs / pi) atan(pi fc / fs).
    const ButterworthDesign tustin = design(order, 3, 128, false);
    const double f3 = 128 / M_PI * std::atan(M_PI * 3 / 128);
    EXPECT_NEAR(magnitude_response(tustin, f3, 128), 1 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(magnitude_response(warped, 0, 128), 1.0, 1e-12);
  }
}

TEST(Butterworth, RefusesInvalidDesigns) {
  ButterworthDesign d;
  ButterworthConfig cfg;
  cfg.order = 0;
  EXPECT_EQ(design_butterworth_lowpass(cfg, &d), Status::kInvalidConfig);
  cfg.order = 9;
  EXPECT_EQ(design_butterworth_lowpass(cfg, &d), Status::kInvalidConfig);
  cfg = ButterworthConfig{};
  cfg.cutoff_hz = 64;  // Nyquist
  EXPECT_EQ(design_butterworth_lowpass(cfg, &d), Status::kInvalidConfig);
  cfg.cutoff_hz = -1;
  EXPECT_EQ(design_butterworth_lowpass(cfg, &d), Status::kInvalidConfig);
}

TEST(SosFilter, UnitDcGainInTheCoreReal) {
  // Sections keep DC gain 1 to the precision of Real; the seed's single direct form rounded to
  // float would not (about 1e-3 off at this fc / fs).
  SosFilter f(design(4, 3, 128, false));
  Real y = 0;
  for (int i = 0; i < 4000; ++i) y = f.process(1);
  EXPECT_NEAR(y, 1.0, test::tol(2e-5, 1e-12));
}

TEST(SosFilter, ImpulseResponseMatchesDirectFormInDouble) {
  const ButterworthDesign d = design(4, 3, 128, true);
  SosFilter f(d);
  std::vector<double> x(300, 0.0), y(300, 0.0);
  x[0] = 1;
  for (int n = 0; n < 300; ++n) {
    double acc = 0;
    for (int k = 0; k <= 4; ++k) {
      if (n - k >= 0) acc += d.b[k] * x[n - k];
      if (k > 0 && n - k >= 0) acc -= d.a[k] * y[n - k];
    }
    y[n] = acc;
    EXPECT_NEAR(f.process(static_cast<Real>(x[n])), y[n], test::tol(2e-6, 1e-12)) << "n " << n;
  }
}

TEST(SosFilter, ResetToStartsAtSteadyState) {
  SosFilter f(design(3, 2, 100, true));
  f.reset_to(Real(9.81));
  // Float round-off in the recursion, amplified by poles near z = 1, stays near 1e-5 relative.
  for (int i = 0; i < 50; ++i) EXPECT_NEAR(f.process(Real(9.81)), 9.81, test::tol(5e-4, 1e-10));
  f.reset();
  EXPECT_LT(f.process(Real(9.81)), 1.0);  // from zero state the first output is far below
}

}  // namespace
}  // namespace indoorfuse::imu
