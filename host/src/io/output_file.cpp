#include "indoorfuse/host/io/output_file.hpp"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {

OutputFile::OutputFile(std::string path) : path_(std::move(path)), part_(path_ + ".part"), out_(part_) {
  if (!out_) {
    done_ = true;  // nothing to remove
    throw InputError(path_, 0, "cannot write file");
  }
}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : path_(std::move(other.path_)),
      part_(std::move(other.part_)),
      out_(std::move(other.out_)),
      finished_(other.finished_),
      done_(other.done_) {
  other.done_ = true;
}

OutputFile::~OutputFile() {
  if (done_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(part_, ec);
}

void OutputFile::finish() {
  if (finished_ || done_) return;
  finished_ = true;
  out_.flush();
  const bool written = static_cast<bool>(out_);
  out_.close();
  if (!written || out_.fail()) {
    std::error_code ec;
    std::filesystem::remove(part_, ec);
    done_ = true;
    throw InputError(path_, 0, "cannot write file");
  }
}

void OutputFile::commit() {
  if (done_) return;
  finish();
  std::error_code ec;
  std::filesystem::rename(part_, path_, ec);
  done_ = true;
  if (ec) {
    std::filesystem::remove(part_, ec);
    throw InputError(path_, 0, "cannot write file");
  }
}

}  // namespace indoorfuse::host
