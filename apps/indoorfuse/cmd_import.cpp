// indoorfuse import FORMAT --input PATH --out LOG [--site-out SITE]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output_paths.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/output_file.hpp"
#include "indoorfuse/host/io/site.hpp"

namespace indoorfuse::apps {
namespace {

struct ImportOptions {
  std::string format;
  std::string input;
  std::string out;
  std::string site_out;
};

/// Makes the folder a file will go into (a missing output folder is not an input error).
void make_parent(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

int run_import(const ImportOptions& opt) {
  try {
    refuse_overwrite({{"--input", opt.input}}, {{"--out", opt.out}, {"--site-out", opt.site_out}});
    host::SkippedFiles skipped;
    const auto recs = host::import_dataset(opt.format, opt.input);
    // --out is a folder when it says so (a trailing '/' or an existing folder) or when there
    // are several recordings; a folder gets NAME.log (or .csv) and NAME.site.json each.
    std::error_code ec;
    const bool to_folder = recs.size() != 1 || (!opt.out.empty() && opt.out.back() == '/') ||
                           std::filesystem::is_directory(opt.out, ec);
    if (!opt.site_out.empty() && !to_folder && (recs.empty() || (recs[0].site.beacons.empty() && recs[0].site.walls.empty()))) {
      throw host::InputError(opt.input, 0, "this format has no beacons and no floor plan: no site to write");
    }
    // Every output is written to its part file first and committed at the end: a failure
    // leaves none of them.
    std::vector<host::OutputFile> outputs;
    std::vector<std::string> lines;
    if (!to_folder) {
      make_parent(opt.out);
      outputs.emplace_back(opt.out);
      outputs.back().stream() << host::recording_log_text(recs[0]);
      lines.push_back(opt.format + ": " + recs[0].source + " -> " + opt.out + " (" +
                      std::to_string(recs[0].events.size()) + " events)");
      if (!opt.site_out.empty()) {
        make_parent(opt.site_out);
        outputs.emplace_back(opt.site_out);
        outputs.back().stream() << host::site_to_json(recs[0].site);
        lines.push_back("site -> " + opt.site_out);
      }
    } else {
      std::filesystem::create_directories(opt.out);
      for (const auto& r : recs) {
        const std::string path = opt.out + "/" + r.name + (r.csv.empty() ? ".log" : ".csv");
        outputs.emplace_back(path);
        outputs.back().stream() << host::recording_log_text(r);
        outputs.back().finish();
        lines.push_back(opt.format + ": " + r.source + " -> " + path + " (" + std::to_string(r.events.size()) + " events)");
        if (!r.site.beacons.empty() || !r.site.walls.empty()) {
          outputs.emplace_back(opt.out + "/" + r.name + ".site.json");
          outputs.back().stream() << host::site_to_json(r.site);
          outputs.back().finish();
        }
      }
    }
    for (host::OutputFile& f : outputs) f.commit();
    for (const std::string& l : lines) std::printf("%s\n", l.c_str());
    // Every file under --input that became no recording and fed none, with why.
    const std::vector<host::SkippedFile> left_out = skipped.files();
    for (const host::SkippedFile& f : left_out) std::printf("skipped %s: %s\n", f.path.c_str(), f.reason.c_str());
    if (!left_out.empty()) std::printf("%zu file(s) under %s skipped\n", left_out.size(), opt.input.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse import: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_import_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ImportOptions>();
  std::string formats;
  for (const std::string& f : host::importer_formats())
    formats += (formats.empty() ? "" : ", ") + f;
  CLI::App* cmd = app.add_subcommand(
      "import",
      "Convert a public dataset into the event log (and a site file).\nFormats: " + formats +
          ".\nA folder input writes one file per recording into the --out folder.");
  cmd->add_option("format", opt->format, "Dataset format")
      ->required()
      ->check(CLI::IsMember(host::importer_formats()));
  cmd->add_option("--input", opt->input, "File or folder of the dataset")->required();
  cmd->add_option("--out", opt->out,
                  "Event log to write, or a folder (several recordings, a trailing /, or an existing "
                  "folder): NAME.log and NAME.site.json per recording")
      ->required();
  cmd->add_option("--site-out", opt->site_out,
                  "Site file to write (formats with beacons; a folder input writes NAME.site.json "
                  "beside each log)");
  cmd->callback([opt, &exit_code] { exit_code = run_import(*opt); });
}

}  // namespace indoorfuse::apps
