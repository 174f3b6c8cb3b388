// Publishing cost: serialising one ILLUM, rotating SH, and fanning a report out
// through the socket server to N watching clients on a unix socket.
#include "probeless/client.hpp"
#include "probeless/publish.hpp"

#include <thread>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

namespace {

probeless::publish::PublishedReport typical_report() {
  probeless::publish::PublishedReport r;
  auto& il = r.report.illumination;
  il.frame_index = 1234;
  il.valid = true;
  il.model = probeless::LightModel::SunUniformSky;
  il.sun_direction_enu = {0.6747, -0.4036, 0.6179};
  il.sun_irradiance = {620, 582.8, 527};
  il.sky_irradiance = {219, 233.1, 252.9};
  for (int i = 0; i < 27; ++i) il.sh_enu[i] = 0.1f * static_cast<float>(i);
  r.report.timings_ms = {{"disparity", 20}, {"geometry", 5}, {"estimate", 3}, {"total", 30}};
  r.host_time = std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
  return r;
}

void BM_IllumMessageToLine(benchmark::State& state) {
  const auto r = typical_report();
  const auto frame = static_cast<probeless::publish::VectorFrame>(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string line = probeless::publish::to_line(probeless::publish::illum_message(r, frame));
    bytes += line.size();
    benchmark::DoNotOptimize(line.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_IllumMessageToLine)->Arg(0)->Arg(1)->Arg(2)->ArgName("frame(enu,yup,camera)");

void BM_ShEnuToYup(benchmark::State& state) {
  std::array<float, 27> sh{};
  for (int i = 0; i < 27; ++i) sh[i] = static_cast<float>(i);
  for (auto _ : state) {
    auto r = probeless::publish::sh_enu_to_yup(sh);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ShEnuToYup);

// One iteration: publish a report and wait until every client has read it.
// Time per iteration = publish latency to the last of N clients.
void BM_PublishToWatchers(benchmark::State& state) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("probeless-bench-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  probeless::publish::ServerOptions options;
  options.unix_path = (dir / "b.sock").string();
  probeless::publish::Server server(options, {});
  server.start();
  std::vector<std::unique_ptr<probeless::publish::LineClient>> clients;
  for (int i = 0; i < state.range(0); ++i) {
    clients.push_back(std::make_unique<probeless::publish::LineClient>(
        probeless::publish::Endpoint{options.unix_path, "", 0}));
    clients.back()->read_line(std::chrono::seconds(5));  // VERSION
    clients.back()->send_line(R"({"cmd":"watch"})");
    clients.back()->read_line(std::chrono::seconds(5));  // WATCH
  }
  while (server.watchers() < clients.size()) std::this_thread::yield();
  auto report = typical_report();
  for (auto _ : state) {
    ++report.report.illumination.frame_index;
    server.publish(report);
    for (auto& c : clients)
      if (!c->read_line(std::chrono::seconds(5))) state.SkipWithError("a client got no report");
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));  // reports delivered
  server.stop();
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_PublishToWatchers)->Arg(1)->Arg(10)->Arg(100)->ArgName("clients")->UseRealTime();

}  // namespace
