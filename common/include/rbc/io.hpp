#pragma once
// Output helpers: every file is written under a temporary name and renamed when complete, so
// a failed or killed run never leaves a torn file.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rbc::io {

// A file that could not be read or written.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An output that could not be written (full disk, file size limit, quota, permissions): the
// tools exit with code 4 (README, exit codes); the message names the file and the OS error.
struct WriteError : IoError {
  using IoError::IoError;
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

// The pid in an AtomicFile temporary's name (<name>.tmp-<pid>), or -1 for any other name;
// `final_name` is then set to <name> (left unchanged otherwise).
long temporary_pid(const std::string& path, std::string* final_name = nullptr);

// Removes the temporaries (<name>.tmp-<pid>) in `dir` left by a process that no longer runs
// (a kill -9, a power cut); a live process's temporaries stay. Returns how many it removed.
int remove_stale_temporaries(const std::filesystem::path& dir);

// Writes text atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

// A 64-bit FNV-1a digest of a file's bytes, as 16 hex digits (to tell whether an input file
// changed, not a cryptographic hash). Throws IoError if the file cannot be read.
std::string file_digest(const std::filesystem::path& path);

// Writes bytes to `tmp` (created or truncated), checking every write and the close; throws
// IoError naming `what` (the final file) and the OS error.
void write_bytes_checked(const std::string& tmp, const std::string& what, const char* data, size_t n);

}  // namespace rbc::io
