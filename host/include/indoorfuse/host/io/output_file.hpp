// An output file that appears whole or not at all: written to PATH.part beside it, renamed onto
// PATH by commit(). A command that fails before committing leaves nothing behind (the
// destructor removes the part file), and one that writes several files commits them together
// at its end, so a failure while writing the second leaves no first one.
#pragma once

#include <fstream>
#include <string>

namespace indoorfuse::host {

class OutputFile {
 public:
  /// Opens PATH.part; InputError(path, "cannot write file") when it cannot.
  explicit OutputFile(std::string path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  OutputFile(OutputFile&& other) noexcept;
  ~OutputFile();

  std::ostream& stream() { return out_; }
  const std::string& path() const { return path_; }
  /// Flushes and closes the part file (a command writing many keeps no descriptor open per
  /// file); InputError when the write failed. commit() does it when not done.
  void finish();
  /// finish(), then renames onto the path; InputError when the write or rename failed.
  void commit();

 private:
  std::string path_;
  std::string part_;
  std::ofstream out_;
  bool finished_ = false;
  bool done_ = false;
};

}  // namespace indoorfuse::host
