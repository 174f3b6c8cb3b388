// Aravis' fake GigE Vision camera (arv-fake-gv-camera-0.8, package
// aravis-tools) as a child process on 127.0.0.1. GigE Vision cameras answer
// on UDP port 3956, so one runs at a time: a lock file serialises the tests
// (ctest runs them in parallel).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace probeless::test {

inline constexpr const char* kFakeGvCamera = "/usr/bin/arv-fake-gv-camera-0.8";
inline constexpr const char* kFakeGvAddress = "127.0.0.1";

class FakeGvCamera {
 public:
  static bool available() { return ::access(kFakeGvCamera, X_OK) == 0; }

  // lost_per_thousand: the camera drops that many stream packets in a thousand (-r).
  explicit FakeGvCamera(int lost_per_thousand = 0) : lost_(lost_per_thousand) {
    lock_ = ::open("/tmp/probeless-fake-gv-camera.lock", O_CREAT | O_RDWR, 0666);
    if (lock_ >= 0) ::flock(lock_, LOCK_EX);
    start();
  }
  ~FakeGvCamera() {
    kill();
    if (lock_ >= 0) ::close(lock_);  // releases the lock
  }
  FakeGvCamera(const FakeGvCamera&) = delete;
  FakeGvCamera& operator=(const FakeGvCamera&) = delete;

  void start() {
    std::vector<std::string> args = {kFakeGvCamera, "-i", kFakeGvAddress};
    if (lost_ > 0) args.insert(args.end(), {"-r", std::to_string(lost_)});
    pid_ = ::fork();
    if (pid_ == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(kFakeGvCamera, argv.data());
      ::_exit(127);
    }
  }
  // SIGKILL: the camera vanishes mid-stream, as when its cable is pulled.
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  int lost_;
  int lock_ = -1;
  pid_t pid_ = -1;
};

}  // namespace probeless::test
