#include "probeless/client.hpp"

#include "publish/server_fixture.hpp"

namespace probeless::test {
namespace {

TEST(ParseTcpEndpoint, HostPortAndIpv6) {
  auto e = publish::parse_tcp_endpoint("127.0.0.1:2950");
  EXPECT_EQ(e.tcp_host, "127.0.0.1");
  EXPECT_EQ(e.tcp_port, 2950);
  e = publish::parse_tcp_endpoint("[::1]:80");
  EXPECT_EQ(e.tcp_host, "::1");
  EXPECT_EQ(e.tcp_port, 80);
  for (const char* bad : {"localhost", ":80", "host:", "host:99999", "host:8o"})
    EXPECT_THROW(publish::parse_tcp_endpoint(bad), std::invalid_argument) << bad;
}

TEST(LineClient, ConnectFailureNamesTheEndpoint) {
  TempDir tmp;
  try {
    publish::LineClient c({(tmp.path() / "none.sock").string(), "", 0});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("none.sock"), std::string::npos);
  }
}

TEST_F(ServerFixture, ReadLineTimesOutWithoutClosing) {
  start();
  publish::LineClient c(unix_ep());
  read_class(c, "VERSION");
  EXPECT_FALSE(c.read_line(50ms));
  EXPECT_FALSE(c.closed());
  c.send_line(R"({"cmd":"version"})");
  read_class(c, "VERSION");
}

}  // namespace
}  // namespace probeless::test
