// indoorfuse site: --compile / --inspect the binary site image a receiver reads from its SD card
// (core/include/indoorfuse/fusion/site_image.hpp), --espresense to convert an ESPresense-companion
// config, --survey to add a recording's adverts to a site's radio-map survey.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "indoorfuse/host/eval/radio_map.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "commands.hpp"
#include "output_paths.hpp"
#include "indoorfuse/fusion/site_image.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/io/output_file.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/serve/serve_config.hpp"

namespace indoorfuse::apps {
namespace {

struct SiteOptions {
  std::string survey;
  std::string site;
  std::string espresense;
  std::string compile;
  std::string inspect;
  std::string config;
  std::string out;
  bool json = false;
};

int run_site(const SiteOptions& opt) {
  try {
    if (!opt.survey.empty()) {
      // A recording with truth as a radio map's survey: each advert at the truth then.
      if (!opt.compile.empty() || !opt.inspect.empty() || !opt.espresense.empty()) {
        throw std::invalid_argument("--survey goes alone with --site SITE.json and --out SITE.json");
      }
      if (opt.site.empty() || opt.out.empty()) throw std::invalid_argument("--survey needs --site SITE.json and --out SITE.json");
      refuse_overwrite({{"--survey", opt.survey}, {"--site", opt.site}}, {{"--out", opt.out}});
      host::Site site = host::load_site(opt.site);
      const host::EventLog log = host::read_event_log(opt.survey);
      if (!log.has_truth()) throw host::InputError(opt.survey, 0, "no truth_pos events: a survey needs where each advert was heard");
      const host::SurveyFromLog got = host::survey_from_log(log, site);
      if (got.points.empty()) throw host::InputError(opt.survey, 0, "no advert of a site beacon within the truth's span");
      const std::size_t before = site.radio_map ? site.radio_map->points.size() : 0;
      if (!site.radio_map) site.radio_map = host::SiteRadioMap{};
      site.radio_map->points.insert(site.radio_map->points.end(), got.points.begin(), got.points.end());
      // What run will read back, and the map it will build (refused here, not at the first run).
      const host::Site back = host::parse_site_text(host::site_to_json(site), opt.out);
      const host::EngineSite engine_site(back);
      const host::BuiltRadioMap* map = engine_site.radio_map();
      host::save_site(opt.out, site);
      std::printf("%s: %zu survey readings from %s (%zu before; left out: %zu of beacons the site lacks, %zu without truth)",
                  opt.out.c_str(), got.points.size(), opt.survey.c_str(), before, got.unknown_beacon, got.without_truth);
      if (map != nullptr) {
        std::printf("; radio map of %zu beacons, bandwidth %.1f m, prior weight %.1f, held-out RMS %.1f dB\n",
                    map->map.fields, map->bandwidth_m, map->prior_weight, map->cv_rmse_db);
      } else {
        std::printf("; the site's radio_map has \"use\": false\n");
      }
      return 0;
    }
    if (!opt.espresense.empty()) {
      // An ESPresense-companion config.yaml as a site: nodes as the fixed radios, floors'
      // bounds as the bounds, floors' rooms as rooms (floor = the floor's place in the file).
      if (!opt.compile.empty() || !opt.inspect.empty()) throw std::invalid_argument("--espresense goes alone with --out SITE.json");
      if (opt.out.empty()) throw std::invalid_argument("--espresense needs --out SITE.json");
      refuse_overwrite({{"--espresense", opt.espresense}}, {{"--out", opt.out}});
      const host::serve::ServeConfig cfg = host::serve::load_serve_config(opt.espresense);
      const host::Site site = cfg.site();
      if (site.beacons.empty()) throw host::InputError(opt.espresense, 0, "no nodes: a site needs its receivers");
      (void)host::parse_site_text(host::site_to_json(site), opt.out);  // what run will read back
      host::save_site(opt.out, site);
      std::printf("%s: %zu nodes, %zu rooms on %zu floors -> %s\n", opt.espresense.c_str(), site.beacons.size(),
                  site.rooms.size(), cfg.floors.size(), opt.out.c_str());
      return 0;
    }
    if (opt.compile.empty() == opt.inspect.empty()) throw std::invalid_argument("give --compile SITE.json or --inspect SITE.bin");
    if (!opt.compile.empty()) {
      if (opt.out.empty()) throw std::invalid_argument("--compile needs --out SITE.bin");
      refuse_overwrite({{"--compile", opt.compile}, {"--config", opt.config}}, {{"--out", opt.out}});
      const host::Site site = host::load_site(opt.compile);
      const fusion::LocalizerConfig cfg =
          host::effective_config(opt.config, std::nullopt, std::nullopt, std::nullopt, host::kMaxReplayParticles);
      const host::EngineSite engine_site(site);
      fusion::SiteImageHeader h;
      h.beacons = site.beacons.size();
      h.has_bounds = engine_site.info().has_bounds;
      h.bounds_min_m = engine_site.info().bounds_min_m;
      h.bounds_max_m = engine_site.info().bounds_max_m;
      h.config = cfg;
      // Every wall of the site (the image has no walls' floors: one plan on the MCU).
      std::vector<fusion::WallSegment> walls;
      for (const host::SiteWall& w : site.walls) {
        walls.push_back({{static_cast<Real>(w.x1_m), static_cast<Real>(w.y1_m)},
                         {static_cast<Real>(w.x2_m), static_cast<Real>(w.y2_m)}});
      }
      h.walls = walls.size();
      std::vector<fusion::SiteImageBeacon> beacons(site.beacons.size());
      for (std::size_t i = 0; i < site.beacons.size(); ++i) {
        const std::string& id = site.beacons[i].id;
        if (id.size() >= fusion::kSiteImageIdBytes) {
          throw host::InputError(opt.compile, 0, "beacon id '" + id + "' is longer than " +
                                                     std::to_string(fusion::kSiteImageIdBytes - 1) + " bytes (the image's limit)");
        }
        std::memcpy(beacons[i].id, id.data(), id.size());
        beacons[i].info = engine_site.info().beacons[i];
      }
      // The site's radio map (decision 0020) travels with it: each mapped beacon's field and spread.
      const fusion::RadioMap* map = engine_site.radio_map() ? &engine_site.radio_map()->map : nullptr;
      std::vector<std::uint8_t> bytes(fusion::site_image_size_for(h, beacons.data(), map));
      std::size_t written = 0;
      const Status st =
          fusion::encode_site_image(h, beacons.data(), bytes.data(), bytes.size(), &written, walls.data(), map);
      if (st != Status::kOk) throw host::InputError(opt.compile, 0, std::string("cannot encode the site: ") + to_string(st));
      host::OutputFile out(opt.out);
      out.stream().write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(written));
      out.commit();
      const std::string mapped =
          map != nullptr ? ", a radio map of " + std::to_string(map->fields) + " beacons" : std::string();
      std::printf("%s: %zu beacons, %zu walls, %s%s, the %s engine config (%zu settings, %zu particles) -> %s (%zu bytes)\n",
                  opt.compile.c_str(), h.beacons, h.walls, h.has_bounds ? "bounds" : "no bounds", mapped.c_str(),
                  fusion::to_string(cfg.mode), fusion::site_image_config_entries(), cfg.pf.filter.particles,
                  opt.out.c_str(), written);
      return 0;
    }
    std::ifstream in(opt.inspect, std::ios::binary);
    if (!in) throw host::InputError(opt.inspect, 0, "cannot open file");
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() > fusion::site_image_size(0xFFFF, 0xFFFF, std::size_t{1} << 24, true, true, std::size_t{1} << 28)) {
      throw host::InputError(opt.inspect, 0, "too large for a site image");
    }
    fusion::SiteImageHeader h;
    const std::size_t n = bytes.size() >= 8 ? static_cast<std::size_t>(bytes[6] | (bytes[7] << 8)) : 0;
    // Walls: as many as the bytes can hold at most (the decoder checks the header's count).
    std::vector<fusion::SiteImageBeacon> beacons(n);
    std::vector<fusion::WallSegment> walls(bytes.size() / fusion::kSiteImageWallBytes);
    std::vector<Real> map_values(bytes.size() / 4);  // as many as the bytes can hold
    fusion::RadioMap map;
    const Status st = fusion::decode_site_image(bytes.data(), bytes.size(), &h, beacons.data(), beacons.size(),
                                                walls.data(), walls.size(), &map, map_values.data(), map_values.size());
    walls.resize(h.walls);
    if (st != Status::kOk) {
      throw host::InputError(opt.inspect, 0, std::string("not a valid site image (") + to_string(st) +
                                                 "): wrong magic, version, length or CRC, or unusable values");
    }
    nlohmann::json j;
    j["config"] = host::config_to_json(h.config);
    if (h.unknown_entries) j["unknown_config_entries"] = h.unknown_entries;
    if (h.has_bounds) {
      j["bounds"] = {{"min_x_m", h.bounds_min_m.x}, {"min_y_m", h.bounds_min_m.y}, {"max_x_m", h.bounds_max_m.x},
                     {"max_y_m", h.bounds_max_m.y}};
    }
    if (!walls.empty()) {
      j["walls"] = nlohmann::json::array();
      for (const fusion::WallSegment& w : walls) {
        j["walls"].push_back({{"x1_m", w.a_m.x}, {"y1_m", w.a_m.y}, {"x2_m", w.b_m.x}, {"y2_m", w.b_m.y}});
      }
    }
    if (h.has_radio_map) {
      j["radio_map"] = {{"origin_x_m", map.origin_m.x}, {"origin_y_m", map.origin_m.y}, {"cell_m", map.cell_m},
                        {"cols", map.cols}, {"rows", map.rows}, {"fields", map.fields}};
    }
    j["beacons"] = nlohmann::json::array();
    for (const fusion::SiteImageBeacon& b : beacons) {
      j["beacons"].push_back({{"id", b.id}, {"x_m", b.info.position_m.x}, {"y_m", b.info.position_m.y},
                              {"z_m", b.info.height_m}, {"rssi_at_1m_dbm", b.info.model.rssi_at_1m_dbm},
                              {"path_loss_exponent", b.info.model.exponent},
                              {"shadowing_sigma_db", b.info.model.shadowing_sigma_db}});
      if (h.has_floors) j["beacons"].back()["floor"] = b.info.floor;
      if (b.info.position_sigma_m >= 0) j["beacons"].back()["position_sigma_m"] = b.info.position_sigma_m;
      if (h.has_radio_map && b.info.map_field >= 0) {
        j["beacons"].back()["map_field"] = b.info.map_field;
        j["beacons"].back()["map_sigma_db"] = b.info.map_sigma_db;
      }
    }
    if (opt.json) {
      std::cout << host::json_text(j) << "\n";
    } else {
      std::printf("%s: a valid site image: %zu beacons, %s%s, engine mode %s with %zu particles (seed %llu)%s\n",
                  opt.inspect.c_str(), n, h.walls ? (std::to_string(h.walls) + " walls, ").c_str() : "",
                  h.has_bounds ? "bounds" : "no bounds", fusion::to_string(h.config.mode),
                  h.config.pf.filter.particles, static_cast<unsigned long long>(h.config.pf.filter.seed),
                  h.unknown_entries ? (", " + std::to_string(h.unknown_entries) + " settings this build does not know").c_str() : "");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse site: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_site_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<SiteOptions>();
  CLI::App* s = app.add_subcommand("site", "Site files: compile one into the image a receiver reads from its SD card, inspect an image, convert an ESPresense config, add a radio-map survey");
  s->add_option("--survey", opt->survey,
                 "Event log with truth (any importer's or the simulator's) whose adverts become the site's radio-map "
                 "survey (--site, --out)");
  s->add_option("--site", opt->site, "With --survey: the site JSON to add the survey to");
  s->add_option("--espresense", opt->espresense, "ESPresense-companion config.yaml to write as a site JSON (--out)");
  s->add_option("--compile", opt->compile, "Site JSON to compile");
  s->add_option("--config", opt->config, "Engine config JSON (default: the best preset): every setting goes into the image");
  s->add_option("--out", opt->out, "Image to write (site.bin on the card)");
  s->add_option("--inspect", opt->inspect, "Check an image and print what it holds");
  s->add_flag("--json", opt->json, "With --inspect: print it as JSON (the site format)");
  s->callback([opt, &exit_code] { exit_code = run_site(*opt); });
}

}  // namespace indoorfuse::apps
