#include "request.hpp"

#include <set>

namespace probeless::publish {
namespace {

using nlohmann::json;

constexpr double kMaxSmoothS = 3600;

std::string check_keys(const json& j, const std::set<std::string>& allowed, const std::string& cmd) {
  for (const auto& [key, value] : j.items()) {
    if (!allowed.count(key)) return "unknown key \"" + key + "\" for cmd \"" + cmd + "\"";
  }
  return "";
}

std::string read_frame(const json& j, VectorFrame& frame) {
  if (!j.contains("frame")) return "";
  if (!j["frame"].is_string()) return "\"frame\" must be a string: \"enu\", \"yup\" or \"camera\"";
  const auto parsed = parse_vector_frame(j["frame"].get<std::string>());
  if (!parsed) return "unknown frame \"" + j["frame"].get<std::string>() + "\" (enu, yup, camera)";
  frame = *parsed;
  return "";
}

}  // namespace

std::variant<Request, std::string> parse_request(std::string_view line) {
  const json j = json::parse(line.begin(), line.end(), nullptr, false);
  if (j.is_discarded()) return std::string("request is not valid JSON");
  if (!j.is_object()) return std::string("request must be a JSON object with a \"cmd\"");
  if (!j.contains("cmd") || !j["cmd"].is_string()) return std::string("request needs \"cmd\" (a string)");
  const std::string cmd = j["cmd"].get<std::string>();
  Request r;
  std::string err;
  if (cmd == "poll") {
    r.kind = Request::Kind::Poll;
    err = check_keys(j, {"cmd", "frame"}, cmd);
    if (err.empty()) err = read_frame(j, r.frame);
  } else if (cmd == "watch") {
    r.kind = Request::Kind::Watch;
    err = check_keys(j, {"cmd", "enable", "every", "frame", "smooth_s"}, cmd);
    if (err.empty()) err = read_frame(j, r.frame);
    if (err.empty() && j.contains("enable")) {
      if (!j["enable"].is_boolean())
        err = "\"enable\" must be true or false";
      else
        r.enable = j["enable"].get<bool>();
    }
    if (err.empty() && j.contains("every")) {
      if (!j["every"].is_number_integer() || j["every"].get<long long>() < 1 ||
          j["every"].get<long long>() > 1000000)
        err = "\"every\" must be an integer from 1 to 1000000";
      else
        r.every = static_cast<long>(j["every"].get<long long>());
    }
    if (err.empty() && j.contains("smooth_s")) {
      const double tau = j["smooth_s"].is_number() ? j["smooth_s"].get<double>() : -1.0;
      if (!(tau >= 0 && tau <= kMaxSmoothS))
        err = "\"smooth_s\" must be a number of seconds from 0 to " + std::to_string(int(kMaxSmoothS));
      else
        r.smooth_s = tau;
    }
  } else if (cmd == "status") {
    r.kind = Request::Kind::Status;
    err = check_keys(j, {"cmd"}, cmd);
  } else if (cmd == "version") {
    r.kind = Request::Kind::Version;
    err = check_keys(j, {"cmd"}, cmd);
  } else {
    err = "unknown cmd \"" + cmd + "\" (poll, watch, status, version)";
  }
  if (!err.empty()) return err;
  return r;
}

}  // namespace probeless::publish
