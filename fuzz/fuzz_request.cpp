// One client request line, as the socket server hands it to parse_request.
// Every input must give a Request or the text of an ERROR, never an exception.
#include "publish/request.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const auto parsed = probeless::publish::parse_request(line);
  if (const auto* error = std::get_if<std::string>(&parsed)) {
    if (error->empty()) __builtin_trap();  // an ERROR must say what is wrong
  } else {
    const auto& r = std::get<probeless::publish::Request>(parsed);
    if (r.every < 1 || r.every > 1000000) __builtin_trap();  // the documented range
  }
  return 0;
}
