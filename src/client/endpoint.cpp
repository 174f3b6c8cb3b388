#include "probeless/client.hpp"

#include <stdexcept>

namespace probeless::publish {

std::string Endpoint::describe() const {
  return unix_path.empty() ? "tcp " + tcp_host + ":" + std::to_string(tcp_port) : "unix " + unix_path;
}

Endpoint parse_tcp_endpoint(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= host_port.size())
    throw std::invalid_argument("expected HOST:PORT, got \"" + host_port + "\"");
  Endpoint e;
  e.tcp_host = host_port.substr(0, colon);
  if (e.tcp_host.size() > 2 && e.tcp_host.front() == '[' && e.tcp_host.back() == ']')
    e.tcp_host = e.tcp_host.substr(1, e.tcp_host.size() - 2);
  const std::string port = host_port.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) > 65535)
    throw std::invalid_argument("bad port \"" + port + "\" in \"" + host_port + "\"");
  e.tcp_port = static_cast<std::uint16_t>(std::stoi(port));
  return e;
}

Endpoint client_endpoint(const std::string& socket, const std::string& tcp) {
  if (!tcp.empty()) return parse_tcp_endpoint(tcp);
  Endpoint e;
  e.unix_path = socket;
  return e;
}

}  // namespace probeless::publish
