#include "fd_limit.hpp"

#include <sys/resource.h>

namespace probeless::service {

std::optional<std::size_t> clients_allowed_by(std::optional<std::size_t> descriptor_limit) {
  if (!descriptor_limit) return std::nullopt;
  return *descriptor_limit > kReservedDescriptors ? *descriptor_limit - kReservedDescriptors : 0;
}

std::optional<std::size_t> descriptor_soft_limit() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return std::nullopt;
  return static_cast<std::size_t>(limit.rlim_cur);
}

}  // namespace probeless::service
