#include "probeless/client.hpp"

#include "publish/server_fixture.hpp"

namespace probeless::test {
namespace {

TEST_F(ServerFixture, ClientPollsBeforeAndAfterTheFirstReport) {
  start();
  publish::Client client(unix_ep(), 5000ms);
  EXPECT_FALSE(client.poll()) << "no frame processed yet";
  server->publish(report(7));
  std::optional<publish::IllumReading> r;
  for (int i = 0; i < 100 && !r; ++i) {
    r = client.poll("enu");
    if (!r) std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(r);
  EXPECT_EQ(r->frame_index, 7);
  EXPECT_EQ(r->frame, "enu");
  EXPECT_NEAR(r->sun_direction[1], 1.0, 1e-9);
}

TEST_F(ServerFixture, ClientWatchesEveryReportInOrder) {
  start();
  publish::Client client(tcp_ep(), 5000ms);
  client.watch(1, "yup");
  wait_watchers(1);
  for (int i = 0; i < 5; ++i) server->publish(report(i));
  for (int i = 0; i < 5; ++i) {
    const auto r = client.next();
    ASSERT_TRUE(r) << i;
    EXPECT_EQ(r->frame_index, i);
    EXPECT_EQ(r->frame, "yup");
  }
}

TEST_F(ServerFixture, ClientErrorsAndClosesThrow) {
  start();
  publish::Client client(unix_ep(), 5000ms);
  client.watch(0);  // every = 0 is refused by the server
  EXPECT_THROW(client.next(), std::runtime_error);
}

}  // namespace
}  // namespace probeless::test
