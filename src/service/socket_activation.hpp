// Socket activation (sd_listen_fds(3)): the listening sockets a service
// manager passes to probelessd (probelessd.socket) replace the configured
// unix socket and TCP address, so clients can connect before the daemon runs
// and while it restarts.
#pragma once

#include <string>
#include <vector>

namespace probeless::service {

struct InheritedSockets {
  std::vector<int> fds;            // listening stream sockets, from SD_LISTEN_FDS_START on
  std::vector<std::string> names;  // FileDescriptorName= of each ("" when unnamed)
};

// The sockets passed to this process (LISTEN_PID/LISTEN_FDS), with the
// environment variables removed so children do not see them. Throws
// std::invalid_argument naming the descriptor when one is not a listening
// stream socket (a socket unit with Accept=yes or a datagram socket: a
// configuration error, exit 78). None outside socket activation.
InheritedSockets take_inherited_sockets();

// "2 sockets passed by the service manager (probeless, probeless-tcp)"
std::string describe(const InheritedSockets& sockets);

}  // namespace probeless::service
