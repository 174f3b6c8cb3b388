#include "eval/child_process.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace probeless {

namespace {

void write_all(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

}  // namespace

ChildResult run_in_child(const std::function<nlohmann::json()>& body) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(fds[0]);
    nlohmann::json out;
    try {
      out = {{"ok", body()}};
    } catch (const std::exception& e) {
      out = {{"error", e.what()}};
    }
    struct rusage usage {};
    ::getrusage(RUSAGE_SELF, &usage);
    out["peak_rss_kb"] = usage.ru_maxrss;
    write_all(fds[1], out.dump());
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (text.empty())
    throw std::runtime_error("benchmark child process died (status " + std::to_string(status) + ")");
  const nlohmann::json out = nlohmann::json::parse(text);
  if (out.contains("error")) throw std::runtime_error(out["error"].get<std::string>());
  return {out["ok"], out["peak_rss_kb"].get<double>() / 1024.0};
}

}  // namespace probeless
