// Socket activation end to end: the real probelessd started by systemd's own
// activator (systemd-socket-activate, as probelessd.socket would start it), and
// the refusal of a descriptor that is not a listening socket.
#include "drivers/tiny_recording.hpp"
#include "probeless/exit_codes.hpp"
#include "publish/server_fixture.hpp"
#include "service/daemon_process.hpp"

#include <signal.h>

namespace probeless::test {
namespace {

const std::filesystem::path kActivator = "/usr/bin/systemd-socket-activate";

struct SocketActivation : ::testing::Test {
  TempDir tmp;
  std::filesystem::path rec() {
    const auto dir = tmp.path() / "rec";
    if (!std::filesystem::exists(dir)) write_tiny_recording(dir, 20);
    return dir;
  }
};

TEST_F(SocketActivation, ServesThePassedSocketToClientsThatConnectedFirst) {
  ASSERT_TRUE(std::filesystem::exists(kActivator)) << "systemd-socket-activate is part of Debian's systemd";
  const std::string path = (tmp.path() / "activated.sock").string();
  const std::string unused = (tmp.path() / "configured.sock").string();
  DaemonProcess d({"-l", path, "--fdname=probeless", probelessd_path().string(), "--replay", rec().string(),
                   "--loop", "--rate", "20", "--no-estimate", "--socket", unused},
                  tmp.path() / "a.log", kActivator);
  for (int i = 0; i < 500 && !std::filesystem::exists(path); ++i) std::this_thread::sleep_for(10ms);
  // The activator holds the socket; this connection waits in its backlog and
  // starts the daemon, which then answers it.
  publish::LineClient c({path, "", 0});
  EXPECT_EQ(read_class(c, "VERSION", 20000ms)["proto_major"], publish::kProtoMajor) << d.log();
  c.send_line(R"({"cmd":"watch"})");
  EXPECT_GE(read_class(c, "ILLUM", 20000ms)["frame_index"].get<std::int64_t>(), 0);
  EXPECT_NE(d.log().find("1 socket passed by the service manager (probeless)"), std::string::npos) << d.log();
  EXPECT_FALSE(std::filesystem::exists(unused)) << "the configured socket is not created under activation";
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_exit(10000ms), kExitOk) << d.log();
  EXPECT_TRUE(std::filesystem::exists(path)) << "the socket unit's path is not the daemon's to remove";
}

TEST_F(SocketActivation, ADescriptorThatIsNotAListeningSocketIsAConfigError) {
  // fd 3 is /dev/null, announced as a socket for this very process ($$ is the
  // pid the exec keeps).
  const std::string script = "exec 3</dev/null; LISTEN_PID=$$ LISTEN_FDS=1 exec " +
                             probelessd_path().string() + " --replay " + rec().string() + " --socket " +
                             (tmp.path() / "s.sock").string();
  DaemonProcess d({"-c", script}, tmp.path() / "b.log", "/bin/bash");
  EXPECT_EQ(d.wait_exit(10000ms), kExitConfig) << d.log();
  EXPECT_NE(d.log().find("descriptor 3 is not a listening stream socket"), std::string::npos) << d.log();
}

}  // namespace
}  // namespace probeless::test
