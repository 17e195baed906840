// indoorfuse import FORMAT --input PATH --out LOG [--site-out SITE]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "commands.hpp"
#include "output_paths.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/io/input_error.hpp"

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

void write_one(const host::ImportedRecording& r, const std::string& path) {
  make_parent(path);
  if (!r.csv.empty()) {
    std::ofstream out(path);
    if (!out) throw host::InputError(path, 0, "cannot write file");
    for (const std::string& line : r.csv) out << line << "\n";
  } else {
    host::write_recording_log(path, r);
  }
}

int run_import(const ImportOptions& opt) {
  try {
    refuse_overwrite({{"--input", opt.input}}, {{"--out", opt.out}, {"--site-out", opt.site_out}});
    const auto recs = host::import_dataset(opt.format, opt.input);
    // --out is a folder when it says so (a trailing '/' or an existing folder) or when there
    // are several recordings; a folder gets NAME.log (or .csv) and NAME.site.json each.
    std::error_code ec;
    const bool to_folder = recs.size() != 1 || (!opt.out.empty() && opt.out.back() == '/') ||
                           std::filesystem::is_directory(opt.out, ec);
    if (!to_folder) {
      write_one(recs[0], opt.out);
      std::printf("%s: %s -> %s (%zu events)\n", opt.format.c_str(), recs[0].source.c_str(),
                  opt.out.c_str(), recs[0].events.size());
    } else {
      std::filesystem::create_directories(opt.out);
      for (const auto& r : recs) {
        const std::string path = opt.out + "/" + r.name + (r.csv.empty() ? ".log" : ".csv");
        write_one(r, path);
        std::printf("%s: %s -> %s (%zu events)\n", opt.format.c_str(), r.source.c_str(),
                    path.c_str(), r.events.size());
        if (!r.site.beacons.empty()) host::save_site(opt.out + "/" + r.name + ".site.json", r.site);
      }
    }
    if (!opt.site_out.empty() && !to_folder) {
      if (recs.empty() || recs[0].site.beacons.empty()) {
        throw host::InputError(opt.input, 0, "this format has no beacons: no site to write");
      }
      make_parent(opt.site_out);
      host::save_site(opt.site_out, recs[0].site);
      std::printf("site -> %s\n", opt.site_out.c_str());
    }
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
