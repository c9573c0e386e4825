#pragma once
// Output helpers: every file is written under a temporary name and renamed when complete, so
// a failed or killed run never leaves a torn file.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rbc::io {

struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const std::string& tmp_path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return final_; }
  void commit();  // rename tmp -> final

 private:
  std::filesystem::path final_;
  std::string tmp_;
  bool committed_ = false;
};

// Creates the directory (and parents) and checks that a file can be created in it. Throws
// IoError naming the directory otherwise.
void ensure_writable_dir(const std::filesystem::path& dir);

// Writes text atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace rbc::io
