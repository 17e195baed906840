#include "indoorfuse/host/localizer_config.hpp"

#include <cmath>
#include <fstream>
#include <set>

#include "indoorfuse/host/input_error.hpp"

namespace indoorfuse::host {
namespace {

using nlohmann::json;

class Reader {
 public:
  Reader(const json& j, std::string source, std::string section)
      : j_(j), source_(std::move(source)), section_(std::move(section)) {
    if (!j_.is_object()) fail("", "must be a JSON object");
  }
  ~Reader() = default;

  void real(const char* key, Real* out) {
    if (!take(key)) return;
    *out = static_cast<Real>(number(key));
  }
  void seconds(const char* key, Duration* out) {
    if (!take(key)) return;
    *out = Duration::from_seconds(number(key));
  }
  void integer(const char* key, int* out) {
    if (!take(key)) return;
    if (!j_[key].is_number_integer()) fail(key, "must be an integer");
    *out = j_[key].get<int>();
  }
  void size(const char* key, std::size_t* out) {
    if (!take(key)) return;
    if (!j_[key].is_number_unsigned()) fail(key, "must be a non-negative integer");
    *out = j_[key].get<std::size_t>();
  }
  void u64(const char* key, std::uint64_t* out) {
    if (!take(key)) return;
    if (!j_[key].is_number_unsigned()) fail(key, "must be a non-negative integer");
    *out = j_[key].get<std::uint64_t>();
  }
  void boolean(const char* key, bool* out) {
    if (!take(key)) return;
    if (!j_[key].is_boolean()) fail(key, "must be true or false");
    *out = j_[key].get<bool>();
  }
  void vec2(const char* key, Vec2* out) {
    if (!take(key)) return;
    const json& v = j_[key];
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
      fail(key, "must be an array of two numbers");
    }
    *out = {static_cast<Real>(v[0].get<double>()), static_cast<Real>(v[1].get<double>())};
  }
  bool has(const char* key) const { return j_.contains(key); }
  const json& at(const char* key) { (void)take(key); return j_[key]; }
  std::string text(const char* key) {
    const json& v = at(key);
    if (!v.is_string()) fail(key, "must be a string");
    return v.get<std::string>();
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!seen_.count(it.key())) fail(it.key(), "unknown key");
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    const std::string where = section_.empty() ? key : section_ + (key.empty() ? "" : "." + key);
    throw InputError(source_, 0, "config " + (where.empty() ? std::string("root") : where) + ": " + why);
  }

 private:
  bool take(const char* key) {
    if (!j_.contains(key)) return false;
    seen_.insert(key);
    return true;
  }
  double number(const char* key) const {
    const json& v = j_[key];
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "must be a finite number");
    return v.get<double>();
  }

  const json& j_;
  std::string source_;
  std::string section_;
  std::set<std::string> seen_;
};

}  // namespace

void apply_config_json(const json& j, const std::string& source, fusion::LocalizerConfig* c) {
  Reader root(j, source, "");
  if (root.has("mode")) {
    fusion::Mode m;
    const std::string name = root.text("mode");
    if (fusion::parse_mode(name.c_str(), &m) != Status::kOk) root.fail("mode", "unknown mode '" + name + "'");
    c->mode = m;
  }
  root.vec2("start_m", &c->start_m);
  root.real("initial_heading_rad", &c->frame.initial_heading_rad);
  if (root.has("heights")) {
    Reader h(root.at("heights"), source, "heights");
    h.boolean("use", &c->use_heights);
    h.real("device_m", &c->device_height_m);
    h.finish();
  }
  if (root.has("rssi")) {
    Reader r(root.at("rssi"), source, "rssi");
    r.real("eta", &c->rssi.eta);
    r.seconds("stale_after_s", &c->rssi.stale_after);
    r.real("sigma_db", &c->rssi_sigma_db);
    r.real("sigma_scale", &c->rssi_sigma_scale);
    r.finish();
  }
  if (root.has("trilateration")) {
    Reader r(root.at("trilateration"), source, "trilateration");
    r.real("max_condition_number", &c->trilateration.max_condition_number);
    r.boolean("check_intersections", &c->trilateration.check_intersections);
    if (r.has("omega_m")) {
      if (r.at("omega_m").is_null()) {
        c->trilateration.use_omega = false;
      } else {
        r.vec2("omega_m", &c->trilateration.omega_m);
        c->trilateration.use_omega = true;
      }
    }
    if (r.has("reference")) {
      const std::string ref = r.text("reference");
      if (ref == "mean") {
        c->trilateration.reference = trilateration::LinearReference::kMean;
      } else if (ref == "last") {
        c->trilateration.reference = trilateration::LinearReference::kLastBeacon;
      } else {
        r.fail("reference", "must be \"mean\" or \"last\"");
      }
    }
    r.boolean("gauss_newton", &c->trilateration.gauss_newton);
    r.finish();
  }
  if (root.has("steps")) {
    Reader r(root.at("steps"), source, "steps");
    r.integer("order", &c->steps.filter.order);
    double cutoff = c->steps.filter.cutoff_hz, rate = c->steps.filter.rate_hz;
    Real tmp = static_cast<Real>(cutoff);
    r.real("cutoff_hz", &tmp);
    cutoff = static_cast<double>(tmp);
    tmp = static_cast<Real>(rate);
    r.real("rate_hz", &tmp);
    rate = static_cast<double>(tmp);
    c->steps.filter.cutoff_hz = cutoff;
    c->steps.filter.rate_hz = rate;
    r.boolean("prewarp", &c->steps.filter.prewarp);
    r.real("min_swing_mps2", &c->steps.detector.min_swing_mps2);
    r.seconds("min_step_interval_s", &c->steps.detector.min_step_interval);
    r.real("kappa", &c->steps.detector.weinberg_kappa);
    r.real("magnitude_min_swing_mps2", &c->magnitude_min_swing_mps2);
    r.finish();
  }
  if (root.has("kf")) {
    Reader r(root.at("kf"), source, "kf");
    Real q = c->kf.process_noise_m2.a, rr = c->kf.measurement_noise_m2.a;
    r.real("q_m2", &q);
    r.real("r_m2", &rr);
    c->kf.process_noise_m2 = Mat2::diagonal(q, q);
    c->kf.measurement_noise_m2 = Mat2::diagonal(rr, rr);
    r.real("p0_m2", &c->kf.initial_variance_m2);
    if (r.has("gate")) {
      if (r.at("gate").is_null()) {
        c->kf.innovation_gate = kRealInfinity;
      } else {
        r.real("gate", &c->kf.innovation_gate);
      }
    }
    r.real("fix_covariance_scale", &c->kf_fix_covariance_scale);
    r.real("min_fix_var_m2", &c->kf_min_fix_var_m2);
    r.finish();
  }
  if (root.has("pf")) {
    Reader r(root.at("pf"), source, "pf");
    fusion::ParticleFilterConfig& p = c->pf;
    r.size("particles", &p.particles);
    r.u64("seed", &p.seed);
    r.real("init_radius_m", &p.init_radius_m);
    r.real("step_length_sigma_m", &p.step_length_sigma_m);
    r.real("heading_sigma_rad", &p.heading_sigma_rad);
    r.real("position_sigma_m", &p.position_sigma_m);
    r.boolean("heading_bias", &p.estimate_heading_bias);
    r.real("heading_bias_init_sigma_rad", &p.heading_bias_init_sigma_rad);
    r.real("heading_bias_walk_rad", &p.heading_bias_walk_rad);
    r.boolean("step_scale", &p.estimate_step_scale);
    r.real("step_scale_init_sigma", &p.step_scale_init_sigma);
    r.real("step_scale_walk", &p.step_scale_walk);
    if (r.has("resample")) {
      const std::string how = r.text("resample");
      if (how == "ess") {
        p.resample = fusion::ResamplePolicy::kEssBelow;
      } else if (how == "every") {
        p.resample = fusion::ResamplePolicy::kEveryUpdate;
      } else {
        r.fail("resample", "must be \"ess\" or \"every\"");
      }
    }
    r.real("ess_threshold", &p.ess_threshold);
    r.real("degeneracy_log_likelihood", &p.degeneracy_log_likelihood);
    r.real("recovery_radius_m", &p.recovery_radius_m);
    r.real("fix_sigma_m", &c->pf_fix_sigma_m);
    r.boolean("tight", &c->pf_tight);
    r.boolean("site_bounds", &c->pf_use_site_bounds);
    r.real("no_imu_walk_m_per_sqrt_s", &c->pf_no_imu_walk_m_per_sqrt_s);
    r.real("rssi_outlier_cap_sigma", &p.rssi_outlier_cap_sigma);
    r.finish();
  }
  if (root.has("radio")) {
    Reader r(root.at("radio"), source, "radio");
    r.boolean("monitor", &c->radio.enabled);
    r.real("bias_prior_sigma_db", &c->radio.bias_prior_sigma_db);
    r.real("bias_walk_db_per_sqrt_s", &c->radio.bias_walk_db_per_sqrt_s);
    r.real("gate_z", &c->radio.gate_z);
    r.finish();
  }
  root.finish();
}

fusion::LocalizerConfig load_localizer_config(const std::string& path, fusion::Mode default_mode) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path, 0, std::string("malformed JSON: ") + e.what());
  }
  fusion::Mode mode = default_mode;
  if (j.is_object() && j.contains("mode") && j["mode"].is_string()) {
    if (fusion::parse_mode(j["mode"].get<std::string>().c_str(), &mode) != Status::kOk) {
      throw InputError(path, 0, "config mode: unknown mode '" + j["mode"].get<std::string>() + "'");
    }
  }
  fusion::LocalizerConfig c = fusion::LocalizerConfig::preset(mode);
  apply_config_json(j, path, &c);
  return c;
}

json config_to_json(const fusion::LocalizerConfig& c) {
  json j;
  j["mode"] = fusion::to_string(c.mode);
  j["start_m"] = {c.start_m.x, c.start_m.y};
  j["initial_heading_rad"] = c.frame.initial_heading_rad;
  j["heights"] = {{"use", c.use_heights}, {"device_m", c.device_height_m}};
  j["rssi"] = {{"eta", c.rssi.eta}, {"stale_after_s", c.rssi.stale_after.seconds()}, {"sigma_db", c.rssi_sigma_db}, {"sigma_scale", c.rssi_sigma_scale}};
  j["trilateration"] = {
      {"max_condition_number", c.trilateration.max_condition_number},
      {"check_intersections", c.trilateration.check_intersections},
      {"omega_m", c.trilateration.use_omega ? json{c.trilateration.omega_m.x, c.trilateration.omega_m.y} : json(nullptr)},
      {"reference", c.trilateration.reference == trilateration::LinearReference::kMean ? "mean" : "last"},
      {"gauss_newton", c.trilateration.gauss_newton}};
  j["steps"] = {{"order", c.steps.filter.order},
                {"cutoff_hz", c.steps.filter.cutoff_hz},
                {"rate_hz", c.steps.filter.rate_hz},
                {"prewarp", c.steps.filter.prewarp},
                {"min_swing_mps2", c.steps.detector.min_swing_mps2},
                {"min_step_interval_s", c.steps.detector.min_step_interval.seconds()},
                {"kappa", c.steps.detector.weinberg_kappa},
                {"magnitude_min_swing_mps2", c.magnitude_min_swing_mps2}};
  j["kf"] = {{"q_m2", c.kf.process_noise_m2.a},
             {"r_m2", c.kf.measurement_noise_m2.a},
             {"p0_m2", c.kf.initial_variance_m2},
             {"gate", std::isfinite(c.kf.innovation_gate) ? json(c.kf.innovation_gate) : json(nullptr)},
             {"fix_covariance_scale", c.kf_fix_covariance_scale},
             {"min_fix_var_m2", c.kf_min_fix_var_m2}};
  const fusion::ParticleFilterConfig& p = c.pf;
  j["pf"] = {{"particles", p.particles},
             {"seed", p.seed},
             {"init_radius_m", p.init_radius_m},
             {"step_length_sigma_m", p.step_length_sigma_m},
             {"heading_sigma_rad", p.heading_sigma_rad},
             {"position_sigma_m", p.position_sigma_m},
             {"heading_bias", p.estimate_heading_bias},
             {"heading_bias_init_sigma_rad", p.heading_bias_init_sigma_rad},
             {"heading_bias_walk_rad", p.heading_bias_walk_rad},
             {"step_scale", p.estimate_step_scale},
             {"step_scale_init_sigma", p.step_scale_init_sigma},
             {"step_scale_walk", p.step_scale_walk},
             {"resample", p.resample == fusion::ResamplePolicy::kEssBelow ? "ess" : "every"},
             {"ess_threshold", p.ess_threshold},
             {"degeneracy_log_likelihood", p.degeneracy_log_likelihood},
             {"recovery_radius_m", p.recovery_radius_m},
             {"fix_sigma_m", c.pf_fix_sigma_m},
             {"tight", c.pf_tight},
             {"site_bounds", c.pf_use_site_bounds},
             {"no_imu_walk_m_per_sqrt_s", c.pf_no_imu_walk_m_per_sqrt_s},
             {"rssi_outlier_cap_sigma", p.rssi_outlier_cap_sigma}};
  j["radio"] = {{"monitor", c.radio.enabled},
                {"bias_prior_sigma_db", c.radio.bias_prior_sigma_db},
                {"bias_walk_db_per_sqrt_s", c.radio.bias_walk_db_per_sqrt_s},
                {"gate_z", c.radio.gate_z}};
  return j;
}

}  // namespace indoorfuse::host
