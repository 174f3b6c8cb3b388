#include "server_fixture.hpp"

#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

namespace probeless::test {
namespace {

TEST_F(ServerFixture, SendsVersionOnConnectOverUnixAndTcp) {
  start();
  for (const auto& ep : {unix_ep(), tcp_ep()}) {
    publish::LineClient c(ep);
    const json v = read_class(c, "VERSION");
    EXPECT_EQ(v["proto_major"], publish::kProtoMajor) << ep.describe();
  }
  struct stat st {};
  ASSERT_EQ(::stat(unix_ep().unix_path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

TEST_F(ServerFixture, PollBeforeAndAfterTheFirstReport) {
  start();
  publish::LineClient c(unix_ep());
  c.send_line(R"({"cmd":"poll"})");
  json j = read_class(c, "ILLUM");
  EXPECT_FALSE(j["valid"].get<bool>());
  server->publish(report(7));
  ASSERT_TRUE(server->flush(2000ms));
  c.send_line(R"({"cmd":"poll","frame":"yup"})");
  j = read_class(c, "ILLUM");
  EXPECT_EQ(j["frame_index"], 7);
  EXPECT_EQ(j["frame"], "yup");
  EXPECT_DOUBLE_EQ(j["primaryLightDirection"][2].get<double>(), -1.0);  // north = -z
}

TEST_F(ServerFixture, WatchDeliversEveryReportInOrderWithDecimation) {
  start();
  publish::LineClient all(tcp_ep()), third(unix_ep());
  all.send_line(R"({"cmd":"watch","enable":true})");
  third.send_line(R"({"cmd":"watch","every":3})");
  EXPECT_EQ(read_class(all, "WATCH")["every"], 1);
  EXPECT_EQ(read_class(third, "WATCH")["every"], 3);
  wait_watchers(2);
  for (int i = 0; i < 10; ++i) server->publish(report(i));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(read_class(all, "ILLUM")["frame_index"], i);
  for (int i : {0, 3, 6, 9}) EXPECT_EQ(read_class(third, "ILLUM")["frame_index"], i);
  third.send_line(R"({"cmd":"watch","enable":false})");
  read_class(third, "WATCH");
  wait_watchers(1);
}

TEST_F(ServerFixture, WatchWithSmoothingLowPassesThatClientOnly) {
  start();
  publish::LineClient plain(unix_ep()), smooth(unix_ep());
  plain.send_line(R"({"cmd":"watch"})");
  smooth.send_line(R"({"cmd":"watch","smooth_s":1.0})");
  EXPECT_EQ(read_class(plain, "WATCH")["smooth_s"], 0.0);
  EXPECT_EQ(read_class(smooth, "WATCH")["smooth_s"], 1.0);
  wait_watchers(2);
  for (int i = 0; i < 2; ++i) {
    auto r = report(i);
    r.report.illumination.t = TimePoint{} + std::chrono::seconds(i);  // 1 s = tau apart
    r.report.illumination.sky_irradiance = {i == 0 ? 1.0 : 2.0, 1.0, 1.0};
    server->publish(r);
  }
  EXPECT_EQ(read_class(plain, "ILLUM")["sky_irradiance"][0], 1.0);
  EXPECT_EQ(read_class(plain, "ILLUM")["sky_irradiance"][0], 2.0);
  EXPECT_EQ(read_class(smooth, "ILLUM")["sky_irradiance"][0], 1.0);  // the first passes as it is
  const json second = read_class(smooth, "ILLUM");
  EXPECT_EQ(second["smooth_s"], 1.0);
  EXPECT_NEAR(second["sky_irradiance"][0].get<double>(), 1.0 + (1.0 - std::exp(-1.0)), 1e-9);
}

TEST_F(ServerFixture, StatusCountsClients) {
  status_info.source_state = SourceState::Streaming;
  status_info.fps = 9.5;
  start();
  publish::LineClient a(unix_ep()), b(tcp_ep());
  read_class(b, "VERSION");
  a.send_line(R"({"cmd":"status"})");
  const json s = read_class(a, "STATUS");
  EXPECT_EQ(s["source_state"], "streaming");
  EXPECT_DOUBLE_EQ(s["fps"].get<double>(), 9.5);
  EXPECT_EQ(s["clients"], 2);
}

TEST_F(ServerFixture, MalformedInputGetsErrorAndTheConnectionStays) {
  start();
  publish::LineClient c(unix_ep());
  for (const char* bad : {"hello", "{\"cmd\":\"nope\"}", "[]", "{\"cmd\":\"poll\",\"x\":1}"}) {
    c.send_line(bad);
    EXPECT_EQ(read_class(c, "ERROR").value("class", ""), "ERROR") << bad;
  }
  c.send_raw(std::string("\x01\xff\xfe\x00garbage\n", 12));
  read_class(c, "ERROR");
  c.send_line(R"({"cmd":"version"})");
  read_class(c, "VERSION");
}

TEST_F(ServerFixture, OverlongLineGetsErrorThenClose) {
  publish::ServerLimits limits;
  limits.max_line_bytes = 100;
  start(limits);
  publish::LineClient c(unix_ep());
  read_class(c, "VERSION");
  c.send_raw(std::string(1000, 'x'));
  const json e = read_class(c, "ERROR");
  EXPECT_NE(e["message"].get<std::string>().find("longer than 100"), std::string::npos);
  EXPECT_FALSE(c.read_line(2000ms));
  EXPECT_TRUE(c.closed());
  // The server still serves others.
  publish::LineClient d(unix_ep());
  read_class(d, "VERSION");
}

TEST_F(ServerFixture, HalfClosedClientGetsItsAnswersThenIsDropped) {
  start();
  publish::LineClient c(tcp_ep());
  c.send_line(R"({"cmd":"status"})");
  c.shutdown_send();
  read_class(c, "STATUS");
  EXPECT_FALSE(c.read_line(2000ms));
  EXPECT_TRUE(c.closed());
  for (int i = 0; i < 200 && server->clients() > 0; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(server->clients(), 0u);
}

TEST_F(ServerFixture, TooManyClientsAreTurnedAway) {
  publish::ServerLimits limits;
  limits.max_clients = 2;
  start(limits);
  publish::LineClient a(unix_ep()), b(unix_ep());
  read_class(a, "VERSION");
  read_class(b, "VERSION");
  publish::LineClient c(unix_ep());
  EXPECT_NE(read_class(c, "ERROR")["message"].get<std::string>().find("too many"), std::string::npos);
}

// Fills the process's descriptor table (RLIMIT_NOFILE lowered to just above
// what is open) and gives it back on destruction.
class DescriptorExhaustion {
 public:
  DescriptorExhaustion() {
    ::getrlimit(RLIMIT_NOFILE, &saved_);
    int highest = 0;
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
      highest = std::max(highest, std::stoi(entry.path().filename().string()));
    rlimit low = saved_;
    low.rlim_cur = static_cast<rlim_t>(highest + 2);
    ::setrlimit(RLIMIT_NOFILE, &low);
    for (int fd; (fd = ::dup(0)) >= 0;) fillers_.push_back(fd);
  }
  ~DescriptorExhaustion() {
    release_all();
    ::setrlimit(RLIMIT_NOFILE, &saved_);
  }
  void release_one() {
    ::close(fillers_.back());
    fillers_.pop_back();
  }
  void release_all() {
    while (!fillers_.empty()) release_one();
  }

 private:
  rlimit saved_{};
  std::vector<int> fillers_;
};

int raw_unix_connect(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  if (fd >= 0 && ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Out of descriptors, accept(2) fails with EMFILE while the connection waits in
// the backlog. The server must back off (a handful of retries, not a loop
// spinning a core), warn once, and serve the client when a descriptor frees.
TEST_F(ServerFixture, AcceptOutOfDescriptorsBacksOffWarnsOnceAndRecovers) {
#if defined(__SANITIZE_ADDRESS__)
  // With the descriptor table full, the sanitizer runtime cannot create the pipe
  // it probes memory with, and then reports every virtual call as a bad vptr.
  // The build without sanitizers runs this test.
  GTEST_SKIP() << "needs a descriptor table the sanitizer runtime does not share";
#endif
  std::mutex m;
  std::vector<std::string> warnings;
  log = [&](const std::string& w) {
    const std::lock_guard lock(m);
    warnings.push_back(w);
  };
  start();
  int client = -1;
  {
    DescriptorExhaustion full;
    full.release_one();
    client = raw_unix_connect(unix_ep().unix_path);  // takes the one free descriptor
    ASSERT_GE(client, 0);
    std::this_thread::sleep_for(500ms);
    {
      const std::lock_guard lock(m);
      ASSERT_EQ(warnings.size(), 1u);
      EXPECT_NE(warnings[0].find("accept failed"), std::string::npos) << warnings[0];
    }
  }
  pollfd p{client, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 3000), 1) << "the waiting client was never served";
  char buf[256] = {};
  ASSERT_GT(::read(client, buf, sizeof buf - 1), 0);
  EXPECT_NE(std::string(buf).find("VERSION"), std::string::npos);
  ::close(client);
  const std::lock_guard lock(m);
  ASSERT_EQ(warnings.size(), 2u);
  // 10 ms doubling: about six attempts in half a second; a spinning loop makes thousands.
  const long failures = std::stol(warnings[1].substr(warnings[1].find("after ") + 6));
  EXPECT_GE(failures, 2);
  EXPECT_LE(failures, 12);
}

// Requests sent in one burst, far more than the client's queue holds, before
// reading anything: every one is answered, in order (the server stops reading
// while the queue is full instead of dropping answers).
TEST_F(ServerFixture, PipelinedRequestsPastTheQueueAreAllAnswered) {
  publish::ServerLimits limits;
  limits.client_queue = 4;
  start(limits);
  publish::LineClient c(unix_ep());
  std::string burst;
  for (int i = 0; i < 200; ++i) burst += i % 2 ? "{\"cmd\":\"version\"}\n" : "{\"cmd\":\"fly\"}\n";
  c.send_raw(burst);
  ASSERT_EQ(read_class(c, "VERSION")["class"], "VERSION");  // the greeting
  for (int i = 0; i < 200; ++i) {
    const auto line = c.read_line(5000ms);
    ASSERT_TRUE(line) << "answer " << i << " missing";
    EXPECT_EQ(json::parse(*line)["class"], i % 2 ? "VERSION" : "ERROR") << "answer " << i;
  }
}

TEST_F(ServerFixture, SlowClientLosesReportsAndIsDroppedWithoutSlowingOthers) {
  publish::ServerLimits limits;
  limits.client_queue = 4;
  limits.client_max_dropped = 50;
  start(limits);
  // A client that asks to watch and never reads, with tiny socket buffers.
  publish::LineClient slow(unix_ep());
  slow.send_line(R"({"cmd":"watch"})");
  publish::LineClient fast(unix_ep());
  fast.send_line(R"({"cmd":"watch"})");
  read_class(fast, "WATCH");
  wait_watchers(2);
  // Reports big enough to fill the kernel buffers of the slow client quickly.
  publish::PublishedReport big = report(0);
  big.report.warning = std::string(64 * 1024, 'w');
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    big.report.illumination.frame_index = i;
    server->publish(big);
    // The fast client keeps up; its reports all arrive in order.
    EXPECT_EQ(read_class(fast, "ILLUM")["frame_index"], i);
  }
  // The slow one lost reports, and past the limit it was disconnected.
  publish::LineClient probe(unix_ep());
  probe.send_line(R"({"cmd":"status"})");
  const json s = read_class(probe, "STATUS");
  EXPECT_GT(s["dropped"]["clients"].get<int>(), 0);
  EXPECT_EQ(s["clients_disconnected_slow"], 1);
  EXPECT_EQ(s["watchers"], 1);
}

TEST_F(ServerFixture, RefusesASecondServerOnTheSameSocket) {
  start();
  publish::ServerOptions o;
  o.unix_path = unix_ep().unix_path;
  publish::Server second(o, {});
  EXPECT_THROW(second.start(), std::runtime_error);
}

TEST_F(ServerFixture, ReplacesAStaleSocketFileAndRemovesItOnStop) {
  const std::string path = unix_ep().unix_path;
  // What a crashed daemon leaves behind: a socket file nobody listens on.
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ::close(fd);
  ASSERT_TRUE(std::filesystem::is_socket(path));
  start();
  publish::LineClient c(unix_ep());
  read_class(c, "VERSION");
  server->stop();
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST_F(ServerFixture, RefusesAPathThatIsNotASocket) {
  std::ofstream(tmp.path() / "p.sock") << "a file";
  EXPECT_THROW(start(), std::runtime_error);
  EXPECT_TRUE(std::filesystem::is_regular_file(tmp.path() / "p.sock"));  // not deleted
}

TEST_F(ServerFixture, BadAddressesAreClearErrors) {
  publish::ServerOptions o;
  o.unix_path = (tmp.path() / "no" / "such" / "dir" / "p.sock").string();
  publish::Server a(o, {});
  try {
    a.start();
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("p.sock"), std::string::npos) << e.what();
  }
  publish::ServerOptions t;
  t.tcp_host = "192.0.2.1";  // TEST-NET: not an address of this host
  t.tcp_port = 0;
  publish::Server b(t, {});
  EXPECT_THROW(b.start(), std::runtime_error);
}

}  // namespace
}  // namespace probeless::test

namespace probeless::test {
namespace {

// A socket bound and listening as a service manager would pass it.
int listening_unix_socket(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(::listen(fd, 16), 0);
  return fd;
}

int listening_tcp_socket() {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(::listen(fd, 16), 0);
  return fd;
}

TEST_F(ServerFixture, ServesInheritedListeningSocketsAndLeavesTheirPaths) {
  const std::string path = (tmp.path() / "activated.sock").string();
  publish::ServerOptions o;
  o.listen_fds = {listening_unix_socket(path), listening_tcp_socket()};
  {
    publish::Server s(o, [this] { return status_info; });
    s.start();
    ASSERT_NE(s.tcp_port(), 0);  // the inherited TCP socket's port
    for (const publish::Endpoint& ep :
         {publish::Endpoint{path, "", 0}, publish::Endpoint{"", "127.0.0.1", s.tcp_port()}}) {
      publish::LineClient c(ep);
      EXPECT_EQ(read_class(c, "VERSION")["proto_major"], publish::kProtoMajor) << ep.describe();
      c.send_line(R"({"cmd":"poll"})");
      EXPECT_FALSE(read_class(c, "ILLUM")["valid"].get<bool>());
    }
    s.stop();
  }
  // The socket file belongs to whoever created it (the socket unit).
  EXPECT_TRUE(std::filesystem::exists(path));
}

TEST_F(ServerFixture, AnInheritedDescriptorThatIsNoSocketIsNamedInTheError) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  publish::ServerOptions o;
  o.listen_fds = {pipe_fds[0]};
  publish::Server s(o, {});
  try {
    s.start();
    ADD_FAILURE() << "a pipe was accepted as a listening socket";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("descriptor " + std::to_string(pipe_fds[0])), std::string::npos)
        << e.what();
  }
  ::close(pipe_fds[0]);
  ::close(pipe_fds[1]);
}

TEST_F(ServerFixture, PublishWaitingForRoomLosesNothing) {
  publish::ServerLimits limits;
  limits.client_queue = 5000;
  start(limits);
  publish::LineClient c(unix_ep());
  c.send_line(R"({"cmd":"watch"})");
  read_class(c, "WATCH");
  wait_watchers(1);
  // Far faster than the I/O thread can write: without waiting, reports would drop.
  for (int i = 0; i < 2000; ++i) EXPECT_TRUE(server->publish(report(i), true));
  for (int i = 0; i < 2000; ++i) ASSERT_EQ(read_class(c, "ILLUM")["frame_index"], i);
}

}  // namespace
}  // namespace probeless::test
