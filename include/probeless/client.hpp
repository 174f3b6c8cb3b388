// The client side of probelessd's protocol (docs/protocol.md), as a small
// library of its own (probeless_client: no OpenCV, no Asio in this header), for
// renderers and tools in C++: connect over a unix socket or TCP, poll or watch,
// and read ILLUM objects as plain structs. Installed with a CMake package
// (find_package(probeless) -> probeless::client) and a pkg-config file
// (probeless-client).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

namespace probeless::publish {

// Where a daemon listens: a unix socket path, or "HOST:PORT" for TCP.
struct Endpoint {
  std::string unix_path;
  std::string tcp_host;
  std::uint16_t tcp_port = 0;
  std::string describe() const;
};

// Parses "HOST:PORT" (IPv6 as "[::1]:2950"). Throws std::invalid_argument.
Endpoint parse_tcp_endpoint(const std::string& host_port);
// --socket PATH or --tcp HOST:PORT (TCP wins when given).
Endpoint client_endpoint(const std::string& socket, const std::string& tcp);

// A blocking connection exchanging newline-delimited JSON lines.
class LineClient {
 public:
  // Connects; throws std::runtime_error naming the endpoint on failure.
  explicit LineClient(const Endpoint& endpoint);
  ~LineClient();
  LineClient(const LineClient&) = delete;
  LineClient& operator=(const LineClient&) = delete;

  // The next line without its newline; nullopt on timeout or when the server
  // closed the connection (see closed()).
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  void send_line(const std::string& line);  // appends the newline
  void send_raw(const std::string& bytes);  // exactly these bytes
  void shutdown_send();                     // half-close: no more requests
  bool closed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The fields of an ILLUM object a renderer lights with (docs/protocol.md has
// them all; `json` keeps the whole line). Vectors in the frame asked for.
struct IllumReading {
  bool valid = false;
  std::string reason;
  std::string model;                           // none, sky_only, sun_uniform_sky, sun_gradient_sky
  std::optional<bool> sun_present;             // null on the wire: not decided yet
  std::int64_t frame_index = -1;               // -1: no frame processed yet
  std::string time;                            // ISO 8601 UTC of the frame ("" before the first)
  std::string frame;                           // enu, yup or camera
  std::array<double, 3> sun_direction{};       // primaryLightDirection, unit, towards the sun
  std::array<double, 3> sun_irradiance{};      // primaryLightIntensity, RGB
  std::array<double, 3> sky_irradiance{};      // RGB
  std::array<double, 3> ratio_sun_over_sky{};  // RGB
  // Radiance SH, 9 x RGB interleaved (docs/protocol.md says which an engine takes):
  std::array<double, 27> sh_ambient{};  // sphericalHarmonicsCoefficients: sky and ground, no sun;
                                        // use it beside a directional light for the sun
  std::array<double, 27> sh_total{};    // sh_total: the sun included; use it alone
  double confidence = 0;
  double shadow_intensity = 0;
  std::string json;  // the line as received
};

// nullopt when the line is not an ILLUM object; throws std::invalid_argument
// for an ILLUM line that is not valid JSON or lacks a field above.
std::optional<IllumReading> parse_illum(const std::string& line);

// poll/watch on top of LineClient; throws std::runtime_error on an ERROR
// answer, and when the server closes the connection.
class Client {
 public:
  explicit Client(const Endpoint& endpoint, std::chrono::milliseconds timeout = std::chrono::seconds(10));
  // The latest estimate (nullopt: the daemon has none yet).
  std::optional<IllumReading> poll(const std::string& frame = "yup");
  // Asks for every `every`-th estimate; read them with next().
  void watch(long every = 1, const std::string& frame = "yup");
  // The next ILLUM while watching; nullopt on timeout.
  std::optional<IllumReading> next();

 private:
  std::optional<std::string> next_of_class(const std::string& cls);
  LineClient lines_;
  std::chrono::milliseconds timeout_;
};

// The body of `probeless poll|watch|status`: send one request, print the
// answers (pretty JSON, or one compact line per object with --json).
struct ClientRequest {
  std::string line;                          // the request, e.g. {"cmd":"poll"}
  std::string answer_class;                  // printed objects: "ILLUM", "STATUS"
  long count = 1;                            // objects to print; 0 = until the server closes
  bool repeat = false;                       // send the request again for each object (poll, status)
  std::chrono::milliseconds interval{1000};  // between repeats
  bool json_lines = false;
  std::chrono::milliseconds timeout{10000};  // waiting for one answer (0 = forever)
};

// Returns the exit code: 0, or 1 after an ERROR from the server, a timeout or
// a closed connection (said on `err`).
int run_client_request(const Endpoint& endpoint, const ClientRequest& request, std::ostream& out,
                       std::ostream& err);

}  // namespace probeless::publish
