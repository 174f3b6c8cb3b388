// max_clients against the process's descriptor limit: each client holds one
// descriptor, and the pipeline needs some of its own (images being read, the
// listening sockets, the journal), so more clients than the limit allows would
// starve the replay of file handles.
#pragma once

#include <cstddef>
#include <optional>

namespace probeless::service {

// Descriptors kept back for everything but clients.
inline constexpr std::size_t kReservedDescriptors = 64;

// The largest max_clients the limit allows (0 when the limit is below the
// reserve), or nullopt when the limit is unlimited or unknown.
std::optional<std::size_t> clients_allowed_by(std::optional<std::size_t> descriptor_limit);

// RLIMIT_NOFILE's soft limit; nullopt when unlimited.
std::optional<std::size_t> descriptor_soft_limit();

}  // namespace probeless::service
