// Publishing: the wire objects of the probeless protocol (docs/protocol.md) and
// the socket server that serves them, newline-delimited JSON, to any number of
// clients over a unix socket and/or TCP.
//
// Frames for vectors and spherical harmonics ("frame" of a watch/poll request):
// - "enu":    x = East, y = North, z = Up (the world frame of the pipeline);
// - "yup":    x = East, y = Up, z = South (= -North): WebXR/ARCore/three.js style,
//             right-handed, y up; the SH are rotated into it (sh_enu_to_yup);
// - "camera": the left camera's OpenCV frame (x right, y down, z forward) for the
//             sun direction; the SH stay in ENU (their "frame" field says so).
#pragma once

#include "probeless/frame_source.hpp"
#include "probeless/illumination.hpp"
#include "probeless/pipeline.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace probeless::publish {

// Protocol version: major changes break clients, minor ones only add fields.
inline constexpr int kProtoMajor = 1;
inline constexpr int kProtoMinor = 1;

enum class VectorFrame { Enu, Yup, Camera };
const char* to_string(VectorFrame frame);
std::optional<VectorFrame> parse_vector_frame(std::string_view name);

// ENU direction -> yup direction: (x, y, z)_yup = (E, U, -N).
cv::Vec3d enu_to_yup(const cv::Vec3d& enu);

// Real orthonormal SH, l <= 2, coefficient k = l*(l+1)+m, RGB interleaved
// (sh[3*k + c]); Y_1,-1 ~ y, Y_1,0 ~ z, Y_1,1 ~ x, Y_2,-2 ~ xy, Y_2,-1 ~ yz,
// Y_2,0 ~ 3z^2-1, Y_2,1 ~ xz, Y_2,2 ~ x^2-y^2. Re-expresses a radiance function
// given in ENU coordinates in yup coordinates (x = x', y = -z', z = y'):
//   c'(1,-1) = c(1,0), c'(1,0) = -c(1,-1), c'(1,1) = c(1,1),
//   c'(2,-2) = c(2,1), c'(2,-1) = -c(2,-1), c'(2,1) = -c(2,-2),
//   c'(2,0) = -c(2,0)/2 - sqrt(3)/2 c(2,2), c'(2,2) = -sqrt(3)/2 c(2,0) + c(2,2)/2.
std::array<float, 27> sh_enu_to_yup(const std::array<float, 27>& sh_enu);

// A number for the wire: non-finite values become null (JSON has no NaN).
nlohmann::json finite_or_null(double value);

// Every field of an Illumination, vectors and SH in `frame`.
nlohmann::json illumination_to_json(const Illumination& illumination, VectorFrame frame);

// One processed frame as the publisher receives it.
struct PublishedReport {
  FrameReport report;
  TimePoint host_time;       // system clock when processing finished
  double latency_ms = 0;     // frame received by the capture thread -> processing finished
  double processing_ms = 0;  // time spent in the processing function
};

// The ILLUM object: class, frame index, acquisition and host time, latency, and
// the illumination (illumination_to_json) merged in.
nlohmann::json illum_message(const PublishedReport& report, VectorFrame frame);
// An ILLUM saying there is no estimate yet (poll before the first frame).
nlohmann::json no_illum_message(VectorFrame frame);

struct StatusInfo {
  SourceState source_state = SourceState::Disconnected;
  std::string source;     // FrameSource::describe()
  double fps = 0;         // processed frames per second (recent)
  double latency_ms = 0;  // mean capture -> processed latency (recent)
  std::uint64_t frames_captured = 0;
  std::uint64_t frames_processed = 0;
  std::uint64_t frames_published = 0;
  std::uint64_t dropped_capture = 0;  // frames dropped because processing was busy
  std::uint64_t dropped_publish = 0;  // reports dropped because publishing was busy
  std::uint64_t source_errors = 0;    // frames the source could not deliver (bad files)
  std::uint64_t clients = 0;          // filled in by the server
  std::uint64_t watchers = 0;         // filled in by the server
  std::uint64_t client_drops = 0;     // reports not delivered to slow clients (filled in by the server)
  std::uint64_t clients_disconnected_slow = 0;
  std::uint64_t accept_errors =
      0;  // connections the OS refused (e.g. out of descriptors; filled in by the server)
  double uptime_s = 0;
};
nlohmann::json status_message(const StatusInfo& status);
nlohmann::json version_message();
nlohmann::json error_message(std::string_view what);
// Compact one-line form with a trailing newline, as sent on the wire.
std::string to_line(const nlohmann::json& message);

// Limits that can change while running (SIGHUP).
struct ServerLimits {
  std::size_t max_clients = 256;          // further connections get an ERROR and are closed
  std::size_t client_queue = 256;         // outgoing messages queued per client
  std::size_t client_max_dropped = 1024;  // a client that lost this many in a row is disconnected
  std::size_t max_line_bytes = 4096;      // longer request lines: ERROR and close
};

struct ServerOptions {
  std::string unix_path;  // empty: no unix socket
  unsigned unix_mode = 0660;
  std::string tcp_host;        // empty: no TCP listener
  std::uint16_t tcp_port = 0;  // 0: an ephemeral port (see Server::tcp_port)
  // Sockets already bound and listening, handed over by the service manager
  // (socket activation): served besides the above; the server owns and closes
  // them but never unlinks their paths.
  std::vector<int> listen_fds;
  ServerLimits limits;
  // Warnings from the I/O thread (accept failures), once per burst; none when empty.
  std::function<void(const std::string&)> log;
};

// Serves VERSION/ILLUM/STATUS/ERROR to its clients on its own I/O thread
// (standalone Asio). publish() may be called from any thread; it never blocks
// on a client: each client has a bounded queue of outgoing lines, and a client
// that does not read loses messages (counted) and is dropped past a limit.
class Server {
 public:
  using StatusFn = std::function<StatusInfo()>;
  Server(ServerOptions options, StatusFn status);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and listens, then runs the I/O thread. Throws std::runtime_error
  // naming the address when a socket cannot be created.
  void start();
  // Closes every connection and the listeners; removes the unix socket file.
  void stop();

  // Hands a report to the I/O thread. If that thread is far behind (64
  // reports pending), the report is dropped (counted as client drops) and
  // false returned, unless wait_for_room: then it waits (lossless replays).
  bool publish(const PublishedReport& report, bool wait_for_room = false);
  // Serves an already connected stream socket (e.g. one end of a socket pair)
  // as a client, under the same limits; the server owns and closes `fd`.
  void adopt(int fd);
  void set_limits(const ServerLimits& limits);
  // Waits until every queued message has been written to its client (or the
  // timeout passed); true when everything was flushed.
  bool flush(std::chrono::milliseconds timeout);

  std::uint16_t tcp_port() const;
  std::size_t clients() const;
  std::size_t watchers() const;

  struct Impl;  // opaque; public so the I/O code can name it

 private:
  std::unique_ptr<Impl> impl_;
};

// ------------------------------------------------------ HTTP and WebSocket
// An optional second listener for browsers (websocketpp on standalone Asio):
// - WebSocket (any path): exactly the socket protocol, one text message per
//   line each way, bridged to `lines` as one of its clients (same limits);
// - GET /frame.jpg: the current left frame;
// - GET /scene.json[?frame=enu|yup]: the static scene as a decimated mesh in
//   world coordinates with normals, the camera, and where its albedo map is;
// - GET /albedo.png: that albedo map (scene_model.hpp), sRGB-encoded;
// - GET / and other paths: the files of web_root (the page), read-only.
// docs/protocol.md ("HTTP and WebSocket") has the formats.
struct HttpOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;  // 0: an ephemeral port (see HttpServer::port)
  std::string web_root;       // the page's directory; "" = no page, only the data
  std::size_t max_clients = 64;
  std::size_t max_message_bytes = 4096;      // longest WebSocket message (the line limit)
  std::size_t max_buffered_bytes = 1 << 20;  // unsent bytes before a WebSocket client counts as slow
  double scene_rebuild_s = 5.0;              // a newer frame rebuilds the scene mesh at most this often
};

class HttpServer {
 public:
  HttpServer(HttpOptions options, Server& lines);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Listens (throws std::runtime_error naming the address) and serves.
  void start();
  void stop();
  // The newest frame's image, scene and light (any thread; never blocks on clients).
  void publish(const PublishedReport& report);
  std::uint16_t port() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace probeless::publish
