#include "probeless/service_config.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "build_paths.hpp"

namespace probeless {
namespace {

ServiceConfig parse(const std::string& text) {
  return parse_service_config(toml::parse(std::string_view(text), std::string_view("test.toml")),
                              "test.toml");
}

// The InputError of parsing `text`; fails when it parses.
InputError error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "parsed: " << text;
  return InputError("", 0, "");
}

TEST(ServiceConfig, DefaultsWithoutAnyKey) {
  const ServiceConfig c = parse("");
  EXPECT_EQ(c.service.socket, kDefaultSocketPath);
  EXPECT_EQ(c.service.socket_mode, 0660u);
  EXPECT_EQ(c.service.tcp_address, "127.0.0.1");
  EXPECT_EQ(c.service.tcp_port, 0);
  EXPECT_EQ(c.source.kind, "replay");
  EXPECT_EQ(c.log.level, "info");
  EXPECT_FALSE(c.site.latitude);
}

TEST(ServiceConfig, EveryKeyIsRead) {
  const ServiceConfig c = parse(R"(
[service]
socket = "/tmp/x.sock"
socket_mode = "0600"
tcp_address = "::1"
tcp_port = 2950
frame_queue = 3
report_queue = 9
max_clients = 17
client_queue = 33
client_max_dropped = 99
max_line_bytes = 2048
[source]
kind = "replay"
path = "/dev/video0"
rate = 2.5
max_rate = true
loop = true
wait_for_clients = 2
[site]
latitude = "48d12'29.5\"N"
longitude = 16.3738
height_m = 190
magnetic_declination_deg = 4.5
[log]
level = "debug"
[pipeline]
preset = "fast"
)");
  EXPECT_EQ(c.service.socket, "/tmp/x.sock");
  EXPECT_EQ(c.service.socket_mode, 0600u);
  EXPECT_EQ(c.service.tcp_address, "::1");
  EXPECT_EQ(c.service.tcp_port, 2950);
  EXPECT_EQ(c.service.frame_queue, 3u);
  EXPECT_EQ(c.service.report_queue, 9u);
  EXPECT_EQ(c.service.limits.max_clients, 17u);
  EXPECT_EQ(c.service.limits.client_queue, 33u);
  EXPECT_EQ(c.service.limits.client_max_dropped, 99u);
  EXPECT_EQ(c.service.limits.max_line_bytes, 2048u);
  EXPECT_EQ(c.source.kind, "replay");
  EXPECT_EQ(c.source.path, "/dev/video0");
  EXPECT_DOUBLE_EQ(c.source.rate, 2.5);
  EXPECT_TRUE(c.source.max_rate);
  EXPECT_TRUE(c.source.loop);
  EXPECT_EQ(c.source.wait_for_clients, 2u);
  EXPECT_EQ(std::get<std::string>(*c.site.latitude), "48d12'29.5\"N");
  EXPECT_DOUBLE_EQ(std::get<double>(*c.site.longitude), 16.3738);
  ASSERT_TRUE(c.site.position);  // 48 deg 12' 29.5" = 48.208194 deg
  EXPECT_NEAR(c.site.position->latitude_deg, 48.0 + 12.0 / 60 + 29.5 / 3600, 1e-9);
  EXPECT_DOUBLE_EQ(c.site.position->longitude_deg, 16.3738);
  EXPECT_DOUBLE_EQ(*c.site.height_m, 190);
  EXPECT_DOUBLE_EQ(*c.site.magnetic_declination_deg, 4.5);
  EXPECT_EQ(c.log.level, "debug");
  EXPECT_TRUE(c.root.contains("pipeline"));  // left for parse_pipeline_config
}

TEST(ServiceConfig, ErrorsNameFileLineAndKey) {
  struct Case {
    std::string text;
    int line;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"[service]\nsoket = \"/x\"\n", 2, "[service] soket: unknown key"},
      {"[service]\nsocket = 5\n", 2, "[service] socket: expected a string"},
      {"[service]\nsocket_mode = \"0999\"\n", 2, "socket_mode"},
      {"[service]\nsocket_mode = 660\n", 2, "socket_mode: expected a string"},
      {"[service]\n\ntcp_port = 70000\n", 3, "tcp_port: must be from 0 to 65535"},
      {"[service]\ntcp_port = \"80\"\n", 2, "tcp_port: expected an integer"},
      {"[service]\ntcp_address = \"\"\n", 2, "tcp_address"},
      {"[service]\nframe_queue = 0\n", 2, "frame_queue"},
      {"[service]\nreport_queue = 1.5\n", 2, "report_queue: expected an integer"},
      {"[service]\nmax_clients = -1\n", 2, "max_clients"},
      {"[service]\nclient_queue = 0\n", 2, "client_queue"},
      {"[service]\nclient_max_dropped = true\n", 2, "client_max_dropped"},
      {"[service]\nmax_line_bytes = 10\n", 2, "max_line_bytes"},
      {"[source]\nkind = \"gige\"\n", 2,
       "[source] kind: \"gige\" is not built into this program (built-in kinds: replay"},
      {"[source]\npath = [1]\n", 2, "[source] path: expected a string"},
      {"[source]\nrate = 0\n", 2, "[source] rate: must be from"},
      {"[source]\nrate = \"fast\"\n", 2, "[source] rate: expected a number"},
      {"[source]\nmax_rate = 1\n", 2, "[source] max_rate: expected true or false"},
      {"[source]\nloop = \"yes\"\n", 2, "[source] loop"},
      {"[source]\nwait_for_clients = -2\n", 2, "wait_for_clients"},
      {"[source]\nlop = true\n", 2, "[source] lop: unknown key"},
      {"[source]\nkind = \"replay\"\n[source.replay]\nspeed = 2\n", 4, "[source.replay] speed: unknown key"},
      {"[source.gige]\nx = 1\n", 1, "[source] gige: unknown key"},
      {"[source]\nkind = \"v4l2\"\n[source.encoders.pan]\nchip = \"gpiochip0\"\nline_a = 1\nline_b = 2\n"
       "linea = 3\n",
       7, "[source.encoders.pan] linea: unknown key"},
      // A replay's frames carry their recorded angles: encoders cannot apply.
      {"[source]\npath = \"rec\"\n\n[source.encoders]\nhold_ms = 250\n", 4,
       "[source.encoders]: the replay source takes no encoders"},
      {"[source.encoders.pan]\nusb = \"1209:7050\"\n", 1,
       "[source.encoders]: the replay source takes no encoders"},
      {"[site]\nlatitude = 91.0\n", 2, "[site] latitude"},
      {"[site]\nlongitude = true\n", 2, "[site] longitude: expected a number"},
      {"[site]\nheight_m = \"high\"\n", 2, "[site] height_m: expected a number"},
      {"[site]\nmagnetic_declination_deg = 200\n", 2, "magnetic_declination_deg"},
      {"[site]\nlat = 1\n", 2, "[site] lat: unknown key"},
      {"[log]\nlevel = \"loud\"\n", 2, "[log] level"},
      {"[log]\nlevel = 3\n", 2, "[log] level: expected a string"},
      {"[log]\nfile = \"x\"\n", 2, "[log] file: unknown key"},
      {"[servcie]\nsocket = \"/x\"\n", 1, "servcie: unknown section"},
      {"service = 3\n", 1, "service: expected a [service] table"},
  };
  for (const auto& c : cases) {
    const InputError e = error_of(c.text);
    EXPECT_EQ(e.file(), "test.toml") << c.text;
    EXPECT_EQ(e.line(), c.line) << c.text << " -> " << e.what();
    EXPECT_NE(std::string(e.what()).find(c.needle), std::string::npos) << c.text << " -> " << e.what();
  }
}

TEST(ServiceConfig, HttpSectionIsOffByDefaultAndOnLoopback) {
  const ServiceConfig d = parse("");
  EXPECT_FALSE(d.http.enabled);
  EXPECT_EQ(d.http.host, "127.0.0.1");
  EXPECT_EQ(d.http.port, 8080);
  EXPECT_FALSE(http_options(d));
  // The default page directory is the install prefix's DATADIR/probeless/web.
  EXPECT_EQ(d.http.web_root, default_web_root());
  EXPECT_EQ(d.http.web_root.front(), '/');
  EXPECT_TRUE(d.http.web_root.ends_with("/share/probeless/web")) << d.http.web_root;
  const ServiceConfig c = parse(R"(
[service]
max_line_bytes = 2048
[http]
enabled = true
bind = "[::1]:9090"
web_root = "/srv/page"
max_clients = 5
)");
  const auto o = http_options(c);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->host, "::1");
  EXPECT_EQ(o->port, 9090);
  EXPECT_EQ(o->web_root, "/srv/page");
  EXPECT_EQ(o->max_clients, 5u);
  EXPECT_EQ(o->max_message_bytes, 2048u);  // a WebSocket message is one request line
  const std::string bad = error_of("[http]\nbind = \"localhost\"\n").what();
  EXPECT_NE(bad.find("bind"), std::string::npos);
  EXPECT_NE(bad.find("test.toml:2"), std::string::npos) << bad;
  EXPECT_NE(std::string(error_of("[http]\nport = 1\n").what()).find("port"), std::string::npos);
  EXPECT_NE(restart_only_changes(d, c).find("[http]"), std::string::npos);
}

TEST(ServiceConfig, LoadReportsSyntaxErrorsWithTheLine) {
  test::TempDir tmp;
  const auto file = tmp.path() / "bad.toml";
  std::ofstream(file) << "[service]\nsocket = \"/x\"\nthis is not toml\n";
  try {
    load_service_config(file);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), 3);
  }
  EXPECT_THROW(load_service_config(tmp.path() / "missing.toml"), InputError);
}

TEST(ServiceConfig, TheShippedExampleIsValid) {
  const auto example = probeless::test::source_dir() / "config" / "probeless.toml";
  const ServiceConfig c = load_service_config(example);
  EXPECT_EQ(c.service.socket, kDefaultSocketPath);
  EXPECT_EQ(c.service.tcp_address, "127.0.0.1");  // loopback unless configured otherwise
}

TEST(ServiceConfig, RestartOnlyChangesAreNamed) {
  const ServiceConfig a = parse("[service]\nmax_clients = 3\n");
  EXPECT_EQ(restart_only_changes(a, parse("[service]\nmax_clients = 9\n[log]\nlevel = \"debug\"\n")), "");
  const std::string r = restart_only_changes(a, parse("[service]\nsocket = \"/y\"\n[source]\nloop = true\n"));
  EXPECT_NE(r.find("[service] socket"), std::string::npos) << r;
  EXPECT_NE(r.find("[source] loop"), std::string::npos) << r;
}

}  // namespace
}  // namespace probeless
