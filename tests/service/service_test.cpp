// The Service in-process, with a fake source and a fake processing function,
// so the tests do not depend on the estimator.
#include "probeless/service.hpp"

#include "publish/server_fixture.hpp"

#include <atomic>
#include <thread>

namespace probeless::test {
namespace {

class FakeSource : public FrameSource {
 public:
  explicit FakeSource(int frames) : frames_(frames) {}
  const Rig& rig() const override { return rig_; }
  std::optional<Frame> next() override {
    if (produced_ >= frames_) {
      finished_ = true;
      return std::nullopt;
    }
    Frame f;
    f.index = produced_++;
    return f;
  }
  SourceState state() const override { return finished_ ? SourceState::Finished : SourceState::Replay; }
  std::string describe() const override { return "fake"; }
  SourceStats stats() const override { return SourceStats{static_cast<std::uint64_t>(produced_), 0, 0, 0}; }
  void stop() override {}

 private:
  Rig rig_;
  int frames_;
  int produced_ = 0;
  std::atomic<bool> finished_{false};
};

FrameReport fake_process(const Frame& f) {
  FrameReport r;
  r.illumination.frame_index = f.index;
  r.illumination.valid = true;
  return r;
}

struct ServiceTest : ::testing::Test {
  TempDir tmp;
  ServiceOptions options() {
    ServiceOptions o;
    o.server.unix_path = (tmp.path() / "s.sock").string();
    return o;
  }
  publish::Endpoint ep() const { return {(tmp.path() / "s.sock").string(), "", 0}; }
};

TEST_F(ServiceTest, LosslessReplayPublishesEveryFrameInOrder) {
  ServiceOptions o = options();
  o.lossless = true;
  o.frame_queue = 2;
  o.report_queue = 2;
  o.wait_for_clients = 1;
  o.server.limits.client_queue = 1000;  // this client reads; the test is about the pipeline's queues
  std::atomic<int> heartbeats{0};
  o.heartbeat = [&] { ++heartbeats; };
  Service service(std::make_unique<FakeSource>(300), fake_process, o);
  service.start();
  publish::LineClient c(ep());
  c.send_line(R"({"cmd":"watch"})");
  read_class(c, "WATCH");
  for (int i = 0; i < 300; ++i) ASSERT_EQ(read_class(c, "ILLUM")["frame_index"], i);
  ASSERT_TRUE(service.wait_finished(10000ms));
  const auto s = service.status();
  EXPECT_EQ(s.frames_processed, 300u);
  EXPECT_EQ(s.frames_published, 300u);
  EXPECT_EQ(s.dropped_capture + s.dropped_publish, 0u);
  EXPECT_EQ(s.source_state, SourceState::Finished);
  EXPECT_GT(heartbeats.load(), 0);
  service.stop();
}

TEST_F(ServiceTest, SlowProcessingDropsFramesInsteadOfQueueing) {
  ServiceOptions o = options();
  o.frame_queue = 2;
  std::atomic<int> calls{0};
  // Slow processing: the capture thread outruns it and the frame queue drops.
  auto slow = [&](const Frame& f) {
    ++calls;
    std::this_thread::sleep_for(2ms);
    return fake_process(f);
  };
  Service service(std::make_unique<FakeSource>(200), slow, o);
  service.start();
  ASSERT_TRUE(service.wait_finished(20000ms));
  const auto s = service.status();
  EXPECT_EQ(s.frames_captured, 200u);
  EXPECT_GT(s.dropped_capture, 0u);
  EXPECT_EQ(s.frames_processed + s.dropped_capture, 200u);
  EXPECT_EQ(static_cast<std::uint64_t>(calls.load()), s.frames_processed);
}

TEST_F(ServiceTest, ProcessingExceptionsDoNotStopTheService) {
  ServiceOptions o = options();
  o.lossless = true;
  auto flaky = [](const Frame& f) {
    if (f.index % 2) throw std::runtime_error("boom");
    return fake_process(f);
  };
  Service service(std::make_unique<FakeSource>(10), flaky, o);
  service.start();
  ASSERT_TRUE(service.wait_finished(10000ms));
  EXPECT_EQ(service.status().frames_published, 5u);
}

TEST_F(ServiceTest, TasksRunBetweenFramesAndStopIsPrompt) {
  ServiceOptions o = options();
  o.wait_for_clients = 1;  // never satisfied: the service idles
  Service service(std::make_unique<FakeSource>(10), fake_process, o);
  service.start();
  std::atomic<bool> ran{false};
  service.run_between_frames([&] { ran = true; });
  for (int i = 0; i < 500 && !ran; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_TRUE(ran);
  EXPECT_FALSE(service.finished());
  publish::LineClient c(ep());
  c.send_line(R"({"cmd":"status"})");
  const json s = read_class(c, "STATUS");
  EXPECT_EQ(s["source"], "fake");
  EXPECT_EQ(s["frames_processed"], 0);
  service.stop();
  EXPECT_FALSE(std::filesystem::exists(ep().unix_path));
}

TEST_F(ServiceTest, ASourceThatThrowsIsReported) {
  class Broken : public FakeSource {
   public:
    Broken() : FakeSource(0) {}
    std::optional<Frame> next() override { throw std::runtime_error("camera unplugged"); }
  };
  Service service(std::make_unique<Broken>(), fake_process, options());
  service.start();
  ASSERT_TRUE(service.wait_finished(5000ms));
  EXPECT_EQ(service.source_error(), "camera unplugged");
}

}  // namespace
}  // namespace probeless::test
