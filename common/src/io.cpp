#include "rbc/io.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace rbc::io {
namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path final_path) : final_(std::move(final_path)) {
  tmp_ = final_.string() + ".tmp-" + std::to_string(::getpid());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  fs::rename(tmp_, final_, ec);
  if (ec) throw WriteError(final_.string() + ": cannot move finished file into place: " + ec.message());
  committed_ = true;
}

void ensure_writable_dir(const fs::path& dir) {
  std::error_code ec;
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) throw WriteError(dir.string() + ": cannot create output directory: " + ec.message());
  const fs::path probe = (dir.empty() ? fs::path(".") : dir) / (".write-test-" + std::to_string(::getpid()));
  std::ofstream f(probe);
  if (!f) throw WriteError(dir.string() + ": output directory is not writable: " + std::strerror(errno));
  f.close();
  fs::remove(probe, ec);
}

void write_bytes_checked(const std::string& tmp, const std::string& what, const char* data, size_t n) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(what + ": cannot open for writing: " + std::strerror(errno));
  size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, data + done, n - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {  // a short write of 0 bytes is a full device too
      const int e = w < 0 ? errno : ENOSPC;
      ::close(fd);
      throw WriteError(what + ": write failed after " + std::to_string(done) + " of " + std::to_string(n) +
                    " bytes: " + std::strerror(e));
    }
    done += static_cast<size_t>(w);
  }
  if (::close(fd) != 0) throw WriteError(what + ": close failed: " + std::strerror(errno));
}

long temporary_pid(const std::string& path, std::string* final_name) {
  const size_t k = path.rfind(".tmp-");
  if (k == std::string::npos || k + 5 >= path.size() || path.size() - (k + 5) > 9) return -1;
  const std::string pid = path.substr(k + 5);
  if (pid.find_first_not_of("0123456789") != std::string::npos) return -1;
  if (final_name) *final_name = path.substr(0, k);
  return std::stol(pid);
}

int remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = temporary_pid(it->path().filename().string());
    if (pid < 0) continue;
    const auto p = static_cast<pid_t>(pid);
    if (p == ::getpid() || ::kill(p, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    std::error_code rm;
    if (fs::remove(it->path(), rm)) ++removed;
  }
  return removed;
}

std::string Digest::hex() const {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h_));
  return hex;
}

std::string file_digest(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  Digest d;
  char buf[1 << 16];
  while (f) {
    f.read(buf, sizeof buf);
    d.bytes(buf, static_cast<size_t>(f.gcount()));
  }
  if (f.bad()) throw IoError(path.string() + ": read failed: " + std::strerror(errno));
  return d.hex();
}

void write_text_file(const fs::path& path, const std::string& text) {
  AtomicFile af(path);
  write_bytes_checked(af.tmp_path(), path.string(), text.data(), text.size());
  af.commit();
}

OutputDir::OutputDir(const fs::path& dir) : dir_(fs::absolute(dir.empty() ? fs::path(".") : dir)) {
  // the topmost directory of the path that does not exist yet: what this object creates
  std::error_code ec;
  for (fs::path p = dir_; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    top_ = p;
    if (p == p.parent_path()) break;
  }
  ensure_writable_dir(dir_);
}

OutputDir::~OutputDir() {
  if (top_.empty()) return;
  std::error_code ec;
  for (fs::path p = dir_;; p = p.parent_path()) {  // only empty ones, only those this object made
    if (!fs::is_empty(p, ec) || ec || !fs::remove(p, ec)) return;
    if (p == top_ || p == p.parent_path()) return;
  }
}

DirLock::DirLock(const fs::path& dir) : path_((dir.empty() ? fs::path(".") : dir) / kName) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(path_.string() + ": cannot open the run directory's lock file: " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      if (e != EWOULDBLOCK)
        throw IoError(path_.string() + ": cannot lock the run directory: " + std::strerror(e));
      std::string pid = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string("?");
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw LockedError(dir.string() + ": the output directory is in use by another run (pid " + pid + ", lock file " +
                        path_.string() + "); one writer per directory: wait for it, stop it, or choose another "
                        "output directory");
    }
    // the lock is ours if the file is still the one at the path (a holder ending at this moment
    // removes it: then the lock just taken is on a file nobody else will open)
    struct stat a {}, b {};
    if (::fstat(fd, &a) == 0 && ::stat(path_.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        const int e = errno;
        ::close(fd);
        throw WriteError(path_.string() + ": cannot write the lock file: " + std::strerror(e));
      }
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw IoError(path_.string() + ": the lock file kept changing under this process (100 tries)");
}

DirLock::~DirLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still holding the lock: see the class comment
  ::close(fd_);
}

void ignore_file_size_signal() { ::signal(SIGXFSZ, SIG_IGN); }

}  // namespace rbc::io
