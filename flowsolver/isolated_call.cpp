#include "isolated_call.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace rbc::flow {
namespace {

bool write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

[[noreturn]] void child(int fd, const std::function<std::string()>& fn) {
  // a crash is the parent's to report: the default action of every crash signal (not a
  // sanitizer's or a fuzzer's handler, which would report it as the parent's own)
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
  char status = 0;
  std::string out;
  try {
    out = fn();
  } catch (const std::exception& e) {
    status = 1;
    out = e.what();
  } catch (...) {
    status = 1;
    out = "an exception of unknown type";
  }
  const bool ok = write_all(fd, &status, 1) && write_all(fd, out.data(), out.size());
  ::_exit(ok ? 0 : 3);  // no atexit handlers, no flush of the parent's stdio buffers
}

}  // namespace

std::string call_isolated(const std::string& what, const std::function<std::string()>& fn) {
  int fd[2];
  if (::pipe(fd) != 0) throw std::runtime_error(what + ": cannot create a pipe: " + std::strerror(errno));
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fd[0]);
    ::close(fd[1]);
    throw std::runtime_error(what + ": cannot fork: " + std::strerror(err));
  }
  if (pid == 0) {
    ::close(fd[0]);
    child(fd[1], fn);
  }
  ::close(fd[1]);
  std::string buf;
  char chunk[65536];
  for (;;) {
    const ssize_t r = ::read(fd[0], chunk, sizeof chunk);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    buf.append(chunk, static_cast<size_t>(r));
  }
  ::close(fd[0]);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(what + ": lost the reading process: " + std::strerror(errno));
  if (WIFSIGNALED(st)) {
    const int sig = WTERMSIG(st);
    const char* name = sigabbrev_np(sig);
    throw std::runtime_error(what + " crashed (SIG" + (name ? name : "?") + ", signal " + std::to_string(sig) + ")");
  }
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0 || buf.empty())
    throw std::runtime_error(what + " stopped without an answer (exit status " +
                             std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) + ")");
  if (buf[0] != 0) throw std::runtime_error(buf.substr(1));
  return buf.substr(1);
}

}  // namespace rbc::flow
