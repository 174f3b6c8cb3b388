// Watches probelessd and prints, per estimate, what a renderer sets: the sun as
// a directional light and, beside it, the ambient SH (the sun not included). Usage: light_from_probeless
// SOCKET [N]
#include <probeless/client.hpp>

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SOCKET [N]\n", argv[0]);
    return 64;
  }
  const long n = argc > 2 ? std::stol(argv[2]) : 5;
  try {
    probeless::publish::Client client({argv[1], "", 0});
    client.watch(1, "yup");
    for (long i = 0; i < n; ++i) {
      const auto r = client.next();
      if (!r) return 1;
      std::printf("frame %lld sun %s dir %.3f %.3f %.3f  ambient sh0 %.4f %.4f %.4f\n",
                  static_cast<long long>(r->frame_index),
                  !r->sun_present ? "unknown" : (*r->sun_present ? "yes" : "no"), r->sun_direction[0],
                  r->sun_direction[1], r->sun_direction[2], r->sh_ambient[0], r->sh_ambient[1],
                  r->sh_ambient[2]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
