#include "rbc/io.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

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
  if (ec) throw IoError(final_.string() + ": cannot move finished file into place: " + ec.message());
  committed_ = true;
}

void ensure_writable_dir(const fs::path& dir) {
  std::error_code ec;
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create output directory: " + ec.message());
  const fs::path probe = (dir.empty() ? fs::path(".") : dir) / (".write-test-" + std::to_string(::getpid()));
  std::ofstream f(probe);
  if (!f) throw IoError(dir.string() + ": output directory is not writable: " + std::strerror(errno));
  f.close();
  fs::remove(probe, ec);
}

void write_text_file(const fs::path& path, const std::string& text) {
  AtomicFile af(path);
  {
    std::ofstream f(af.tmp_path());
    if (!f) throw IoError(path.string() + ": cannot open for writing");
    f << text;
    if (!f) throw IoError(path.string() + ": write failed");
  }
  af.commit();
}

}  // namespace rbc::io
