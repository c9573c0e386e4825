#pragma once
// Output helpers: every file is written under a temporary name and renamed when complete, so
// a failed or killed run never leaves a torn file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <type_traits>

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

// A 64-bit FNV-1a digest, as 16 hex digits: to tell whether an input changed, not a
// cryptographic hash. Feed it bytes (or trivially copyable values), then read hex().
class Digest {
 public:
  void bytes(const void* data, size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 1099511628211ull;
  }
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  std::string hex() const;

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

// The Digest of a file's bytes. Throws IoError if the file cannot be read.
std::string file_digest(const std::filesystem::path& path);

// Writes bytes to `tmp` (created or truncated), checking every write and the close; throws
// IoError naming `what` (the final file) and the OS error.
void write_bytes_checked(const std::string& tmp, const std::string& what, const char* data, size_t n);

// Creates an output directory (ensure_writable_dir) and, where this object made it (and its
// parents), removes them again at destruction while they are empty: a refusal after the directory was made (a bad
// membrane file, a scene too large, a second writer) leaves nothing behind. Declare it before
// the DirLock of the same directory, so that the lock file is gone first.
class OutputDir {
 public:
  explicit OutputDir(const std::filesystem::path& dir);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

 private:
  std::filesystem::path dir_;
  std::filesystem::path top_;  // the topmost directory this object created (empty: none)
};

// A run directory that another live process is writing (DirLock): the tools exit 2.
struct LockedError : IoError {
  using IoError::IoError;
};

// One writer per output directory: an exclusive flock(2) on DIR/run.lock, held for the
// object's life and released by the kernel on any exit (kill -9 included). The holder's pid is
// written into the file; a second process is refused at once with LockedError naming it. The
// file is removed when the holder ends normally; one left by a killed process is taken over
// (its lock is gone with it). After taking the lock the file is checked to be still the one
// at the path (another holder may have removed it in between): otherwise it tries again.
class DirLock {
 public:
  static constexpr const char* kName = "run.lock";
  explicit DirLock(const std::filesystem::path& dir);  // throws LockedError or IoError
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

// Ignore SIGXFSZ (a file size limit, `ulimit -f`): a write past the limit then fails with
// EFBIG, and the tools take their full-disk path (exit 4, the previous files intact) instead
// of being killed with no message and temporaries left behind. Every tool calls it first.
void ignore_file_size_signal();

}  // namespace rbc::io
