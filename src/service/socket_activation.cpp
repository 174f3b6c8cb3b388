#include "socket_activation.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace probeless::service {

InheritedSockets take_inherited_sockets() {
  char** names = nullptr;
  // unset_environment = 1: the variables name this process only.
  const int n = sd_listen_fds_with_names(1, &names);
  if (n < 0) throw std::invalid_argument(std::string("socket activation: ") + std::strerror(-n));
  InheritedSockets sockets;
  for (int i = 0; i < n; ++i) {
    const int fd = SD_LISTEN_FDS_START + i;
    sockets.fds.push_back(fd);
    sockets.names.emplace_back(names && names[i] ? names[i] : "");
    if (names) std::free(names[i]);
  }
  std::free(names);
  for (int fd : sockets.fds) {
    // listening = 1: an Accept=yes unit passes connected sockets instead.
    if (sd_is_socket(fd, AF_UNSPEC, SOCK_STREAM, 1) <= 0)
      throw std::invalid_argument("socket activation: descriptor " + std::to_string(fd) +
                                  " is not a listening stream socket (the socket unit needs "
                                  "ListenStream= and Accept=no)");
  }
  return sockets;
}

std::string describe(const InheritedSockets& sockets) {
  const std::size_t n = sockets.fds.size();
  std::string text = std::to_string(n) + (n == 1 ? " socket" : " sockets") + " passed by the service manager";
  std::string names;
  for (const auto& name : sockets.names)
    if (!name.empty() && name != "unknown") names += (names.empty() ? "" : ", ") + name;
  if (!names.empty()) text += " (" + names + ")";
  return text;
}

}  // namespace probeless::service
