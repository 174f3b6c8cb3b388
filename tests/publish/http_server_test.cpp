#include "http_client.hpp"
#include "server_fixture.hpp"

#include "probeless/image_file.hpp"

#include <fstream>
#include <thread>

namespace probeless::test {
namespace {

// A camera 1.6 m above flat ground, looking north and down: only ground in view.
std::shared_ptr<const SceneSnapshot> ground_scene() {
  auto s = std::make_shared<SceneSnapshot>();
  s->frame_index = 3;
  s->camera.width = 64;
  s->camera.height = 48;
  s->camera.fx = s->camera.fy = 40;
  s->camera.cx = 31.5;
  s->camera.cy = 23.5;
  const double p = 60 * CV_PI / 180;
  const cv::Vec3d x(1, 0, 0), z(0, std::cos(p), -std::sin(p)), y = z.cross(x);
  s->pose.R_world_from_camera = cv::Matx33d(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  s->pose.camera_position_m = {0, 0, 1.6};
  cv::Mat depth(48, 64, CV_32FC1);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const cv::Vec3d d = s->pose.R_world_from_camera * cv::Vec3d((u - 31.5) / 40, (v - 23.5) / 40, 1);
      depth.at<float>(v, u) = static_cast<float>(-1.6 / d[2]);
    }
  s->depth = depth;
  s->normals_world = cv::Mat(48, 64, CV_32FC3, cv::Scalar(0, 0, 1));
  s->vsky = cv::Mat(48, 64, CV_32FC1, cv::Scalar(1));
  s->linear_rgb = cv::Mat(48, 64, CV_32FC3, cv::Scalar(0.1, 0.1, 0.1));
  s->left_encoded = cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 120, 150));
  return s;
}

struct HttpFixture : ServerFixture {
  std::unique_ptr<publish::HttpServer> http;
  void start_http(publish::HttpOptions o = {}) {
    start();
    std::ofstream(tmp.path() / "index.html") << "<!doctype html><title>probeless</title>";
    o.host = "127.0.0.1";
    o.port = 0;
    o.web_root = tmp.path().string();
    o.scene_rebuild_s = 0;
    http = std::make_unique<publish::HttpServer>(o, *server);
    http->start();
  }
  void publish_scene() {
    auto r = report(3);
    r.report.illumination.sky_irradiance = {0.3, 0.3, 0.3};
    r.report.illumination.sun_irradiance = {0.9, 0.9, 0.9};
    r.report.illumination.sun_direction_enu = cv::normalize(cv::Vec3d(0.2, -0.5, 0.8));
    r.report.scene = ground_scene();
    http->publish(r);
  }
  void TearDown() override {
    if (http) http->stop();
  }
};

TEST_F(HttpFixture, ServesThePageAndRefusesWhatIsNotThere) {
  start_http();
  const auto page = http_request(http->port(), "GET", "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.headers.find("text/html"), std::string::npos);
  EXPECT_NE(page.body.find("probeless"), std::string::npos);
  EXPECT_EQ(http_request(http->port(), "GET", "/../../etc/passwd").status, 404);
  EXPECT_EQ(http_request(http->port(), "GET", "/nothing.js").status, 404);
  EXPECT_EQ(http_request(http->port(), "GET", "/index.exe").status, 404);
  EXPECT_EQ(http_request(http->port(), "POST", "/").status, 405);
  EXPECT_EQ(http_request(http->port(), "GET", "/frame.jpg").status, 503);  // nothing processed yet
  EXPECT_EQ(http_request(http->port(), "GET", "/scene.json").status, 503);
}

TEST_F(HttpFixture, ServesTheFrameTheSceneMeshAndItsAlbedo) {
  start_http();
  publish_scene();
  const auto jpg = http_request(http->port(), "GET", "/frame.jpg");
  ASSERT_EQ(jpg.status, 200);
  const cv::Mat img = probeless::decode_jpeg(
      std::span(reinterpret_cast<const std::uint8_t*>(jpg.body.data()), jpg.body.size()), "frame.jpg");
  ASSERT_EQ(img.size(), cv::Size(64, 48));
  EXPECT_NEAR(img.at<cv::Vec3b>(20, 20)[2], 90, 3);  // red (BGR order after decoding)

  const auto js = http_request(http->port(), "GET", "/scene.json?frame=yup");
  ASSERT_EQ(js.status, 200);
  const json scene = json::parse(js.body);
  EXPECT_EQ(scene["class"], "SCENE");
  EXPECT_EQ(scene["frame"], "yup");
  EXPECT_EQ(scene["grid"]["width"], 8);
  EXPECT_EQ(scene["indices"].size(), 6u * 7 * 5);
  for (std::size_t i = 1; i < scene["positions"].size(); i += 3)  // y is up in the yup frame
    EXPECT_NEAR(scene["positions"][i].get<double>(), 0.0, 1e-3);
  EXPECT_NEAR(scene["camera_position"][1].get<double>(), 1.6, 1e-9);
  EXPECT_EQ(scene["response"]["kind"], "srgb");
  EXPECT_EQ(http_request(http->port(), "GET", "/scene.json?frame=ned").status, 400);

  const auto png = http_request(http->port(), "GET", scene["albedo"].get<std::string>());
  ASSERT_EQ(png.status, 200);
  const cv::Mat albedo = probeless::decode_png(
      std::span(reinterpret_cast<const std::uint8_t*>(png.body.data()), png.body.size()), "albedo.png");
  ASSERT_EQ(albedo.size(), cv::Size(64, 48));  // the image's size: the texture keeps its detail
  // 0.1 = a (0.3 + s_z 0.9) / pi: a = 0.308 (below 1: albedo_scale 1), sRGB-encoded 150.
  EXPECT_EQ(scene["albedo_scale"], 1.0);
  const double a = 0.1 * CV_PI / (0.3 + cv::normalize(cv::Vec3d(0.2, -0.5, 0.8))[2] * 0.9);
  const double encoded = 255 * (1.055 * std::pow(a, 1 / 2.4) - 0.055);
  EXPECT_NEAR(albedo.at<cv::Vec4b>(20, 30)[1], encoded, 1.5);
  EXPECT_EQ(albedo.at<cv::Vec4b>(20, 30)[3], 255);
}

TEST_F(HttpFixture, TheWebSocketSpeaksTheSocketProtocol) {
  start_http();
  WsClient ws(http->port());
  ASSERT_TRUE(ws.upgraded()) << ws.handshake();
  const auto version = ws.read_class("VERSION");
  ASSERT_TRUE(version);
  EXPECT_EQ(json::parse(*version)["proto_minor"], publish::kProtoMinor);
  ws.send_text(R"({"cmd":"watch","frame":"yup","smooth_s":2})");
  const auto watch = ws.read_class("WATCH");
  ASSERT_TRUE(watch);
  EXPECT_EQ(json::parse(*watch)["smooth_s"], 2.0);
  wait_watchers(1);
  server->publish(report(11));
  const auto illum = ws.read_class("ILLUM");
  ASSERT_TRUE(illum);
  EXPECT_EQ(json::parse(*illum)["frame_index"], 11);
  ws.send_text("not json");
  const auto error = ws.read_class("ERROR");
  ASSERT_TRUE(error);
  EXPECT_NE(error->find("not valid JSON"), std::string::npos);
  ws.send_text(R"({"cmd":"status"})");
  ASSERT_TRUE(ws.read_class("STATUS"));
}

TEST_F(HttpFixture, AnOversizedMessageClosesOnlyThatWebSocket) {
  publish::HttpOptions o;
  o.max_message_bytes = 256;
  start_http(o);
  WsClient big(http->port()), other(http->port());
  ASSERT_TRUE(big.read_class("VERSION"));
  ASSERT_TRUE(other.read_class("VERSION"));
  big.send_text(std::string(1000, 'x'));
  std::optional<WsClient::Frame> f;
  do f = big.read();
  while (f && f->opcode != 8);
  ASSERT_TRUE(f) << "no close frame";
  EXPECT_EQ(f->close_code(), 1009);  // message too big
  other.send_text(R"({"cmd":"version"})");
  EXPECT_TRUE(other.read_class("VERSION"));
}

TEST_F(HttpFixture, ASlowWebSocketClientIsDroppedAndTheOthersAreNot) {
  publish::ServerLimits limits;
  limits.client_queue = 4;
  limits.client_max_dropped = 8;
  publish::HttpOptions o;
  o.max_buffered_bytes = 4096;
  ServerFixture::start(limits);
  std::ofstream(tmp.path() / "index.html") << "x";
  o.host = "127.0.0.1";
  o.port = 0;
  http = std::make_unique<publish::HttpServer>(o, *server);
  http->start();
  WsClient slow(http->port(), 4096), fast(http->port());
  slow.send_text(R"({"cmd":"watch"})");
  fast.send_text(R"({"cmd":"watch"})");
  wait_watchers(2);
  // The slow one never reads; the fast one reads everything.
  int got = 0;
  const int n = 3000;  // some MB: more than the kernel buffers on the way hold
  for (int i = 0; i < n; ++i) {
    server->publish(report(i), true);
    while (auto m = fast.read(std::chrono::milliseconds(got < i ? 200 : 0)))
      if (m->payload.find("\"ILLUM\"") != std::string::npos) ++got;
  }
  for (int i = 0; i < 200 && server->watchers() > 1; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(server->watchers(), 1u);  // the slow one was disconnected
  EXPECT_GE(got, n - 10);             // the fast one lost (almost) nothing
}

}  // namespace
}  // namespace probeless::test
