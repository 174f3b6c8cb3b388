// The HTTP + WebSocket endpoint's content: the page's files, the frame, the
// scene mesh and its albedo. The listener itself is http_endpoint.cpp.
#include "http_endpoint.hpp"
#include "probeless/publish.hpp"
#include "scene_json.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

namespace probeless::publish {
namespace {

namespace fs = std::filesystem;

HttpReply text(int status, const std::string& body) {
  HttpReply r;
  r.status = status;
  r.body = body + "\n";
  return r;
}

const char* content_type(const std::string& ext) {
  static const std::map<std::string, const char*> types = {{".html", "text/html; charset=utf-8"},
                                                           {".js", "text/javascript; charset=utf-8"},
                                                           {".mjs", "text/javascript; charset=utf-8"},
                                                           {".css", "text/css; charset=utf-8"},
                                                           {".json", "application/json"},
                                                           {".png", "image/png"},
                                                           {".jpg", "image/jpeg"},
                                                           {".svg", "image/svg+xml"},
                                                           {".map", "application/json"}};
  const auto it = types.find(ext);
  return it == types.end() ? nullptr : it->second;
}

// A file of the page: only plain names under web_root, no "..", known types.
HttpReply static_file(const std::string& root, const std::string& path) {
  if (root.empty()) return text(404, "no page is served (set [http] web_root)");
  const std::string rel = path == "/" ? "index.html" : path.substr(1);
  if (rel.find("..") != std::string::npos ||
      rel.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-/") !=
          std::string::npos)
    return text(404, "not found: " + path);
  const fs::path file = fs::path(root) / rel;
  const char* type = content_type(file.extension().string());
  std::error_code ec;
  if (!type || !fs::is_regular_file(file, ec)) return text(404, "not found: " + path);
  std::ifstream in(file, std::ios::binary);
  std::ostringstream body;
  body << in.rdbuf();
  HttpReply r;
  r.content_type = type;
  r.body = body.str();
  return r;
}

// Lights that give the same albedo within 2 %: same model, E_up and sun share.
bool same_light(const Illumination& a, const Illumination& b) {
  const auto e_up = [](const Illumination& il) {
    const double s_up = std::max(0.0, il.sun_direction_enu[2]);
    const auto Y = [](const Rgb& v) { return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]; };
    return Y(il.sky_irradiance) + s_up * Y(il.sun_irradiance);
  };
  const double ea = e_up(a), eb = e_up(b);
  return a.model == b.model && std::abs(ea - eb) <= 0.02 * std::max(ea, eb) &&
         std::abs(a.shadow_intensity - b.shadow_intensity) <= 0.02;
}

std::string query_value(const std::string& query, const std::string& key) {
  std::istringstream in(query);
  std::string pair;
  while (std::getline(in, pair, '&')) {
    const std::size_t eq = pair.find('=');
    if (pair.substr(0, eq) == key) return eq == std::string::npos ? "" : pair.substr(eq + 1);
  }
  return "";
}

}  // namespace

struct HttpServer::Impl {
  HttpOptions options;
  Server& lines;
  std::unique_ptr<HttpEndpoint> endpoint;

  std::mutex mutex;  // guards the four below (publish() runs on another thread)
  std::shared_ptr<const SceneSnapshot> snapshot;
  Illumination light;  // the newest valid estimate
  std::shared_ptr<const SceneModel> model;
  std::shared_ptr<const SceneSnapshot> model_snapshot;
  Illumination model_light;  // the light the model's albedo was estimated under
  std::chrono::steady_clock::time_point model_built{};

  Impl(HttpOptions o, Server& l) : options(std::move(o)), lines(l) {}

  HttpReply get(const std::string& path, const std::string& query);
  // The scene model, (re)built from the newest snapshot when due; null before any.
  struct Scene {
    std::shared_ptr<const SceneModel> model;
    std::shared_ptr<const SceneSnapshot> snapshot;
    Illumination light;
  };
  Scene scene(bool may_rebuild);
};

HttpServer::Impl::Scene HttpServer::Impl::scene(bool may_rebuild) {
  std::shared_ptr<const SceneSnapshot> snap;
  Illumination il;
  {
    std::lock_guard lock(mutex);
    const auto now = std::chrono::steady_clock::now();
    // The albedo is only right under the light it was estimated with: a
    // different light rebuilds at once, a newer frame at most every scene_rebuild_s.
    const bool new_light = model && !same_light(light, model_light);
    const bool new_frame = model && snapshot != model_snapshot &&
                           now - model_built >= std::chrono::duration<double>(options.scene_rebuild_s);
    const bool due = !model || (may_rebuild && (new_light || new_frame));
    if (!due || !snapshot || !light.valid) return {model, model_snapshot, model_light};
    snap = snapshot;
    il = light;
  }
  // Built outside the lock: it takes a while, and publish() must not wait for it.
  auto built = std::make_shared<const SceneModel>(build_scene_model(*snap, il));
  std::lock_guard lock(mutex);
  model = built;
  model_snapshot = snap;
  model_light = il;
  model_built = std::chrono::steady_clock::now();
  return {model, model_snapshot, model_light};
}

HttpReply HttpServer::Impl::get(const std::string& path, const std::string& query) {
  if (path == "/frame.jpg") {
    std::shared_ptr<const SceneSnapshot> snap;
    {
      std::lock_guard lock(mutex);
      snap = snapshot;
    }
    if (!snap) return text(503, "no frame processed yet");
    HttpReply r;
    r.content_type = "image/jpeg";
    r.body = frame_jpeg(*snap);
    return r;
  }
  if (path == "/scene.json" || path == "/albedo.png") {
    const auto [model, snap, used] = scene(path == "/scene.json");
    if (!model) return text(503, "no scene yet: it needs a processed frame with an estimate");
    HttpReply r;
    if (path == "/albedo.png") {
      r.content_type = "image/png";
      r.body = albedo_png(*model);
      return r;
    }
    const std::string f = query_value(query, "frame");
    const auto frame = f.empty() ? std::optional<VectorFrame>(VectorFrame::Enu) : parse_vector_frame(f);
    if (!frame || *frame == VectorFrame::Camera)
      return text(400, "frame must be enu or yup, got \"" + f + "\"");
    r.content_type = "application/json";
    r.body = scene_json(*model, *snap, used, *frame).dump();
    return r;
  }
  return static_file(options.web_root, path);
}

HttpServer::HttpServer(HttpOptions options, Server& lines)
    : impl_(std::make_unique<Impl>(std::move(options), lines)) {
  HttpEndpointOptions eo;
  eo.host = impl_->options.host;
  eo.port = impl_->options.port;
  eo.max_clients = impl_->options.max_clients;
  eo.max_message_bytes = impl_->options.max_message_bytes;
  eo.max_buffered_bytes = impl_->options.max_buffered_bytes;
  Impl* impl = impl_.get();
  impl_->endpoint = std::make_unique<HttpEndpoint>(
      eo, [impl](int fd) { impl->lines.adopt(fd); },
      [impl](const std::string& path, const std::string& query) { return impl->get(path, query); });
}

HttpServer::~HttpServer() { stop(); }

void HttpServer::start() { impl_->endpoint->start(); }
void HttpServer::stop() { impl_->endpoint->stop(); }
std::uint16_t HttpServer::port() const { return impl_->endpoint->port(); }

void HttpServer::publish(const PublishedReport& report) {
  std::lock_guard lock(impl_->mutex);
  if (report.report.scene) impl_->snapshot = report.report.scene;
  if (report.report.illumination.valid) impl_->light = report.report.illumination;
}

}  // namespace probeless::publish
