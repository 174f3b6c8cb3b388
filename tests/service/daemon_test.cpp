// End-to-end: the real probelessd on a temporary unix socket and loopback TCP,
// real clients. --no-estimate keeps these about the transport (the estimator's
// speed is measured elsewhere); --wait-clients makes "every frame arrives" exact.
#include "drivers/tiny_recording.hpp"
#include "probeless/exit_codes.hpp"
#include "publish/server_fixture.hpp"
#include "service/daemon_process.hpp"

#include <sys/resource.h>

#include <random>
#include <regex>

namespace probeless::test {
namespace {

struct DaemonTest : ::testing::Test {
  TempDir tmp;
  std::string sock() const { return (tmp.path() / "d.sock").string(); }
  publish::Endpoint ep() const { return {sock(), "", 0}; }
  std::filesystem::path rec() {
    const auto dir = tmp.path() / "rec";
    if (!std::filesystem::exists(dir)) write_tiny_recording(dir, 20);
    return dir;
  }
  std::unique_ptr<DaemonProcess> run(std::vector<std::string> args) {
    args.insert(args.end(), {"--socket", sock()});
    auto d = std::make_unique<DaemonProcess>(args, tmp.path() / "daemon.log");
    EXPECT_TRUE(d->wait_log("serving")) << d->log();
    return d;
  }
  std::string write_config(const std::string& name, const std::string& text) {
    const auto p = tmp.path() / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

TEST_F(DaemonTest, ReplaysTheDemoToAWatcherAndExitsWhenDone) {
  PROBELESS_REQUIRE_DEMO(demo);
  auto d = run({"--replay", demo.string(), "--max-rate", "--wait-clients", "1", "--no-estimate"});
  publish::LineClient c(ep());
  const json v = read_class(c, "VERSION");
  EXPECT_EQ(v["proto_major"], publish::kProtoMajor);
  c.send_line(R"({"cmd":"poll"})");
  EXPECT_FALSE(read_class(c, "ILLUM")["valid"].get<bool>());  // nothing processed yet
  c.send_line(R"({"cmd":"status"})");
  EXPECT_EQ(read_class(c, "STATUS")["source_state"], "replay");
  c.send_line(R"({"cmd":"watch","enable":true})");
  const RecordingReader reader(demo);
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const json j = read_class(c, "ILLUM", 20000ms);
    EXPECT_EQ(j["frame_index"], reader.entries()[i].index);
    EXPECT_EQ(j["time"], format_iso8601_utc(reader.entries()[i].t, 3));
  }
  // All published: the daemon ends by itself, exit 0.
  EXPECT_EQ(d->wait_exit(10000ms), 0) << d->log();
  EXPECT_FALSE(std::filesystem::exists(sock()));
}

TEST_F(DaemonTest, TwoHundredClientsEachReceiveEveryReport) {
  const int n_clients = 200;
  auto d = run({"--replay", rec().string(), "--max-rate", "--wait-clients", std::to_string(n_clients),
                "--no-estimate"});
  std::vector<std::unique_ptr<publish::LineClient>> clients;
  for (int i = 0; i < n_clients; ++i) {
    clients.push_back(std::make_unique<publish::LineClient>(ep()));
    clients.back()->send_line(R"({"cmd":"watch"})");
  }
  for (auto& c : clients) {
    for (int i = 0; i < 20; ++i) ASSERT_EQ(read_class(*c, "ILLUM", 20000ms)["frame_index"], i);
  }
  EXPECT_EQ(d->wait_exit(10000ms), 0) << d->log();
}

TEST_F(DaemonTest, ClientsThatNeverReadDoNotSlowOthersOrGrowMemory) {
  const std::string cfg =
      write_config("slow.toml", "[service]\nclient_queue = 32\nclient_max_dropped = 100000000\n");
  auto d = run({"--config", cfg, "--replay", rec().string(), "--loop", "--rate", "40", "--no-estimate",
                "--tcp", "127.0.0.1:0"});
  std::smatch m;
  const std::string log = d->log();
  ASSERT_TRUE(std::regex_search(log, m, std::regex("tcp 127\\.0\\.0\\.1:([0-9]+)"))) << log;
  const publish::Endpoint tcp{"", "127.0.0.1", static_cast<std::uint16_t>(std::stoi(m[1]))};
  std::vector<std::unique_ptr<publish::LineClient>> sleepers;
  for (int i = 0; i < 10; ++i) {
    sleepers.push_back(std::make_unique<publish::LineClient>(i % 2 ? ep() : tcp));
    sleepers.back()->send_line(R"({"cmd":"watch"})");
  }
  publish::LineClient reader(tcp);
  reader.send_line(R"({"cmd":"watch"})");
  read_class(reader, "WATCH");
  // ~160 reports/s for 3 s: far more than the sleepers' socket buffers and queues hold.
  long rss_after_1s = 0;
  std::int64_t last = -1;
  int received = 0;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < 3s) {
    const json j = read_class(reader, "ILLUM");
    ASSERT_GT(j["frame_index"].get<std::int64_t>(), last);
    last = j["frame_index"].get<std::int64_t>();
    ++received;
    if (!rss_after_1s && std::chrono::steady_clock::now() - start > 1s) rss_after_1s = d->vmrss_kb();
  }
  const long rss_end = d->vmrss_kb();
  reader.send_line(R"({"cmd":"status"})");
  const json s = read_class(reader, "STATUS");
  EXPECT_GT(received, 200);  // the reader was not held back by the sleepers
  EXPECT_GT(s["dropped"]["clients"].get<long>(), 0) << s.dump();
  EXPECT_EQ(s["clients"], 11);
  ASSERT_GT(rss_after_1s, 0);
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer keeps freed memory in its quarantine (up to 256 MB), so
  // resident memory grows by design there; the bound is checked in the plain build.
  (void)rss_end;
#else
  EXPECT_LT(rss_end, rss_after_1s + 16 * 1024)
      << "VmRSS grew from " << rss_after_1s << " to " << rss_end << " kB";
#endif
  d->signal(SIGTERM);
  EXPECT_EQ(d->wait_exit(5000ms), 0);
}

TEST_F(DaemonTest, MalformedInputGetsErrorsAndTheDaemonStaysUp) {
  auto d = run({"--replay", rec().string(), "--loop", "--no-estimate"});
  std::mt19937 rng(3);
  {
    publish::LineClient c(ep());
    std::string junk(3000, '\0');
    for (auto& ch : junk) ch = static_cast<char>(rng());
    for (auto& ch : junk)
      if (ch == '\n') ch = ' ';
    c.send_line(junk);
    read_class(c, "ERROR");
    for (const char* bad : {"{\"cmd\":", "{\"cmd\":\"launch\"}", "42", "{\"cmd\":\"watch\",\"every\":-1}"}) {
      c.send_line(bad);
      EXPECT_FALSE(read_class(c, "ERROR")["message"].get<std::string>().empty()) << bad;
    }
  }
  {
    publish::LineClient huge(ep());
    // The server answers ERROR and closes after the cap, possibly while the
    // rest of the line is still being written: a broken pipe here is that close.
    try {
      huge.send_raw(std::string(100000, '{'));
    } catch (const std::exception&) {
    }
    read_class(huge, "ERROR");
    EXPECT_FALSE(huge.read_line(5000ms));
    EXPECT_TRUE(huge.closed());
  }
  {
    publish::LineClient half(ep());
    half.send_raw(R"({"cmd":"poll"})");  // no newline, then half-close
    half.shutdown_send();
  }
  {
    publish::LineClient gone(ep());
    gone.send_line(R"({"cmd":"watch"})");
  }  // closed without reading
  publish::LineClient ok(ep());
  ok.send_line(R"({"cmd":"poll"})");
  EXPECT_EQ(read_class(ok, "ILLUM")["class"], "ILLUM");
  EXPECT_TRUE(d->running());
}

TEST_F(DaemonTest, SighupWithABrokenConfigKeepsTheOldOne) {
  const std::string cfg = write_config("p.toml", "[log]\nlevel = \"info\"\n");
  auto d = run({"--config", cfg, "--replay", rec().string(), "--loop", "--no-estimate"});
  write_config("p.toml", "[log]\nlevel = \"info\"\n[service]\nmax_clinets = 4\n");
  d->signal(SIGHUP);
  EXPECT_TRUE(d->wait_log("keeping the previous configuration")) << d->log();
  EXPECT_NE(d->log().find("max_clinets: unknown key"), std::string::npos) << d->log();
  EXPECT_NE(d->log().find("<3>reload of"), std::string::npos);  // an error-priority journal line
  publish::LineClient c(ep());
  read_class(c, "VERSION");
  // A valid change that needs a restart is applied where possible and named.
  write_config("p.toml", "[service]\nframe_queue = 7\nmax_clients = 9\n");
  d->signal(SIGHUP);
  EXPECT_TRUE(d->wait_log("reloaded " + cfg)) << d->log();
  EXPECT_NE(d->log().find("restart probelessd to apply: [service] frame_queue"), std::string::npos)
      << d->log();
  EXPECT_TRUE(d->running());
}

TEST_F(DaemonTest, SigtermStopsCleanlyWithinOneSecond) {
  auto d = run({"--replay", rec().string(), "--loop", "--no-estimate"});
  publish::LineClient c(ep());
  c.send_line(R"({"cmd":"watch"})");
  read_class(c, "ILLUM");
  d->signal(SIGTERM);
  EXPECT_EQ(d->wait_exit(1000ms), 0) << d->log();
  EXPECT_FALSE(std::filesystem::exists(sock()));
}

TEST_F(DaemonTest, CheckConfig) {
  const std::string good =
      write_config("good.toml", "[service]\nmax_clients = 3\n[source]\npath = \"" + rec().string() + "\"\n");
  const std::string bad = write_config("bad.toml", "[service]\n\nmax_clients = \"three\"\n");
  DaemonProcess ok({"--check-config", good}, tmp.path() / "ok.log");
  EXPECT_EQ(ok.wait_exit(10000ms), 0);
  EXPECT_EQ(ok.log(), "ok\n");
  DaemonProcess ko({"--check-config", bad}, tmp.path() / "ko.log");
  EXPECT_EQ(ko.wait_exit(10000ms), kExitConfig);
  EXPECT_NE(ko.log().find(bad + ":3: [service] max_clients: expected an integer"), std::string::npos)
      << ko.log();
}

// --check-config builds what start-up builds: what it passes starts, what it
// refuses would not have.
TEST_F(DaemonTest, CheckConfigRefusesWhatStartUpWouldRefuse) {
  const std::string source = "[source]\npath = \"" + rec().string() + "\"\n";
  auto check = [&](const std::string& name, const std::string& text) {
    DaemonProcess d({"--check-config", write_config(name, text)}, tmp.path() / (name + ".log"));
    const auto code = d.wait_exit(10000ms);
    return std::make_pair(code, d.log());
  };
  EXPECT_EQ(check("ok.toml", source).first, kExitOk);
  const auto [site_code, site_log] =
      check("site.toml", source + "[site]\nlatitude = \"garbage\"\nlongitude = 1\n");
  EXPECT_EQ(site_code, kExitConfig);
  EXPECT_NE(site_log.find("site.toml:4: [site] latitude: cannot read position"), std::string::npos)
      << site_log;
  const std::string long_socket = "[service]\nsocket = \"/tmp/" + std::string(200, 'x') + "\"\n";
  EXPECT_EQ(check("sock.toml", source + long_socket).first, kExitConfig);
  const auto [none_code, none_log] = check("none.toml", "[source]\nkind = \"replay\"\n");
  EXPECT_EQ(none_code, kExitConfig);
  EXPECT_NE(none_log.find("[source] path"), std::string::npos) << none_log;
  EXPECT_EQ(check("gone.toml", "[source]\npath = \"/nonexistent-rec\"\n").first, kExitNoInput);
}

// Encoders cannot apply to a replay (its frames carry their recorded angles):
// refused by the check, whether the file or --replay makes the source a replay.
TEST_F(DaemonTest, CheckConfigRefusesEncodersOnAReplay) {
  const std::string pan = "[source.encoders.pan]\nchip = \"gpiochip0\"\nline_a = 1\nline_b = 2\n";
  const std::string file = write_config("enc.toml", "[source]\npath = \"" + rec().string() + "\"\n" + pan);
  DaemonProcess d({"--check-config", file}, tmp.path() / "enc.log");
  EXPECT_EQ(d.wait_exit(10000ms), kExitConfig);
  EXPECT_NE(d.log().find(file + ":3: [source.encoders]: the replay source takes no encoders"),
            std::string::npos)
      << d.log();
  const std::string camera = write_config(
      "cam.toml", "[source]\nkind = \"v4l2\"\n[source.v4l2]\ndevice = \"/dev/video0\"\nrig = \"" +
                      (rec() / "recording.json").string() + "\"\n" + pan);
  DaemonProcess replayed({"--check-config", camera, "--replay", rec().string()}, tmp.path() / "cam.log");
  EXPECT_EQ(replayed.wait_exit(10000ms), kExitConfig);
  EXPECT_NE(replayed.log().find(camera + ": [source.encoders]: the replay source takes no encoders"),
            std::string::npos)
      << replayed.log();
}

TEST_F(DaemonTest, VersionPrintsTheReleaseAndProtocol) {
  DaemonProcess d({"--version"}, tmp.path() / "v.log");
  EXPECT_EQ(d.wait_exit(10000ms), kExitOk);
  EXPECT_NE(d.log().find(std::string("probelessd ") + PROBELESS_TEST_VERSION + " (protocol "),
            std::string::npos)
      << d.log();
}

TEST_F(DaemonTest, AnUnknownOptionIsAUsageError) {
  DaemonProcess d({"--frobnicate"}, tmp.path() / "u.log");
  EXPECT_EQ(d.wait_exit(10000ms), kExitUsage);
}

// Every frame fails (recording.json's camera is wider than the images): nothing
// was served, which a supervisor must see as a failure, not as a finished replay.
TEST_F(DaemonTest, ARecordingWithNoUsableFrameExitsNoInput) {
  const auto dir = rec();
  ASSERT_TRUE(widen_camera_past_the_images(dir));
  DaemonProcess d({"--replay", dir.string(), "--max-rate", "--socket", sock(), "--no-estimate"},
                  tmp.path() / "n.log");
  EXPECT_EQ(d.wait_exit(10000ms), kExitNoInput) << d.log();
  EXPECT_NE(d.log().find("no usable frame (20 could not be read)"), std::string::npos) << d.log();
}

// RLIMIT_NOFILE 96 leaves 32 descriptors for clients: max_clients is capped
// (and said), the clients past it are turned away, and the replay, which
// needs descriptors of its own for the images, goes on.
TEST_F(DaemonTest, TheDescriptorLimitCapsClientsAndTheReplayGoesOn) {
  rlimit saved{};
  ::getrlimit(RLIMIT_NOFILE, &saved);
  rlimit low = saved;
  low.rlim_cur = 96;
  ::setrlimit(RLIMIT_NOFILE, &low);
  auto d =
      std::make_unique<DaemonProcess>(std::vector<std::string>{"--replay", rec().string(), "--loop", "--rate",
                                                               "20", "--no-estimate", "--socket", sock()},
                                      tmp.path() / "fd.log");
  ::setrlimit(RLIMIT_NOFILE, &saved);
  ASSERT_TRUE(d->wait_log("serving")) << d->log();
  EXPECT_NE(d->log().find("max_clients 256 capped to 32"), std::string::npos) << d->log();
  std::vector<std::unique_ptr<publish::LineClient>> held;
  for (int i = 0; i < 100; ++i) held.push_back(std::make_unique<publish::LineClient>(ep()));
  held.front()->send_line(R"({"cmd":"watch"})");
  const std::int64_t first = read_class(*held.front(), "ILLUM")["frame_index"];
  EXPECT_GT(read_class(*held.front(), "ILLUM")["frame_index"].get<std::int64_t>(), first);
  EXPECT_NE(read_class(*held.back(), "ERROR")["message"].get<std::string>().find("too many clients"),
            std::string::npos);
  EXPECT_FALSE(d->wait_exit(200ms)) << d->log();
}

TEST_F(DaemonTest, UnwritableSocketDirectoryIsAClearError) {
  const std::string cfg = write_config("s.toml", "[service]\nsocket = \"/nonexistent-probeless/x.sock\"\n");
  DaemonProcess d({"--config", cfg, "--replay", rec().string()}, tmp.path() / "s.log");
  EXPECT_EQ(d.wait_exit(10000ms), kExitCantCreate);
  EXPECT_NE(d.log().find("not writable"), std::string::npos) << d.log();
  EXPECT_NE(d.log().find("--socket"), std::string::npos) << d.log();
}

TEST_F(DaemonTest, CorruptRecordingExitsWithTheError) {
  const auto dir = tmp.path() / "corrupt";
  write_tiny_recording(dir, 3);
  std::ofstream(dir / "frames.jsonl", std::ios::app) << "{\"index\": 3, \"t\": \"yesterday\"}\n";
  DaemonProcess d({"--replay", dir.string(), "--socket", sock()}, tmp.path() / "c.log");
  EXPECT_EQ(d.wait_exit(10000ms), kExitNoInput);
  EXPECT_NE(d.log().find("frames.jsonl:4"), std::string::npos) << d.log();
}

TEST_F(DaemonTest, UnreadableFrameIsLoggedAndTheReplayGoesOn) {
  const auto dir = tmp.path() / "holes";
  write_tiny_recording(dir, 4);
  std::filesystem::remove(dir / "right" / "000002.png");
  auto d = run({"--replay", dir.string(), "--max-rate", "--wait-clients", "1", "--no-estimate"});
  publish::LineClient c(ep());
  c.send_line(R"({"cmd":"watch"})");
  for (int i : {0, 1, 3}) EXPECT_EQ(read_class(c, "ILLUM")["frame_index"], i);
  c.send_line(R"({"cmd":"status"})");
  EXPECT_EQ(read_class(c, "STATUS")["source_errors"], 1);
  EXPECT_EQ(d->wait_exit(10000ms), 0);
  EXPECT_NE(d->log().find("000002.png"), std::string::npos) << d->log();
}

}  // namespace
}  // namespace probeless::test
