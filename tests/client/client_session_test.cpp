#include "probeless/client.hpp"

#include "publish/server_fixture.hpp"

#include <sstream>

namespace probeless::test {
namespace {

TEST_F(ServerFixture, ClientPrintsPolledObjects) {
  start();
  server->publish(report(5));
  ASSERT_TRUE(server->flush(2000ms));
  publish::ClientRequest r;
  r.line = R"({"cmd":"poll"})";
  r.answer_class = "ILLUM";
  r.count = 2;
  r.repeat = true;
  r.interval = 1ms;
  r.json_lines = true;
  std::ostringstream out, err;
  EXPECT_EQ(publish::run_client_request(unix_ep(), r, out, err), 0) << err.str();
  std::istringstream lines(out.str());
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(json::parse(line)["frame_index"], 5);
    ++n;
  }
  EXPECT_EQ(n, 2);  // one compact line per object, VERSION not printed
}

TEST_F(ServerFixture, ClientPrettyPrintsAndReportsServerErrors) {
  start();
  publish::ClientRequest r;
  r.line = R"({"cmd":"status"})";
  r.answer_class = "STATUS";
  std::ostringstream out, err;
  EXPECT_EQ(publish::run_client_request(tcp_ep(), r, out, err), 0);
  EXPECT_NE(out.str().find("\n  \"class\": \"STATUS\""), std::string::npos) << out.str();
  r.line = R"({"cmd":"bogus"})";
  std::ostringstream out2, err2;
  EXPECT_EQ(publish::run_client_request(tcp_ep(), r, out2, err2), 1);
  EXPECT_NE(err2.str().find("unknown cmd"), std::string::npos) << err2.str();
}

TEST(ClientEndpoint, TcpWinsOverTheSocket) {
  EXPECT_EQ(publish::client_endpoint("/x.sock", "").unix_path, "/x.sock");
  EXPECT_EQ(publish::client_endpoint("/x.sock", "127.0.0.1:9").tcp_port, 9);
}

}  // namespace
}  // namespace probeless::test
