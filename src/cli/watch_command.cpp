// probeless watch: print every new illumination report (ILLUM) the daemon publishes.
#include "cli/commands.hpp"
#include "probeless/client.hpp"
#include "probeless/service_config.hpp"

#include <nlohmann/json.hpp>

#include <iostream>

namespace {

struct WatchArgs {
  std::string socket = probeless::kDefaultSocketPath, tcp, frame = "enu";
  bool json = false;
  long count = 0, every = 1;
  double smooth_s = 0;
};

const probeless::cli::Registration reg{
    "watch", [](CLI::App& app) {
      auto args = std::make_shared<WatchArgs>();
      CLI::App* sub =
          app.add_subcommand("watch", "print the illumination reports of probelessd as they come");
      sub->add_option("--socket", args->socket, "unix socket of the daemon");
      sub->add_option("--tcp", args->tcp, "HOST:PORT of the daemon (instead of the unix socket)");
      sub->add_option("--frame", args->frame, "enu, yup or camera")
          ->check(CLI::IsMember({"enu", "yup", "camera"}));
      sub->add_option("--every", args->every, "only every N-th report")->check(CLI::PositiveNumber);
      sub->add_option("--smooth", args->smooth_s, "low-pass the light with this time constant (s, 0..3600)")
          ->check(CLI::Range(0.0, 3600.0));
      sub->add_flag("--json", args->json, "one compact JSON line per object");
      sub->add_option("--count", args->count, "stop after N reports (default: until the daemon ends)")
          ->check(CLI::NonNegativeNumber);
      sub->callback([args] {
        probeless::cli::run_command("watch", [args] {
          probeless::publish::ClientRequest r;
          r.line = nlohmann::json{{"cmd", "watch"},
                                  {"enable", true},
                                  {"every", args->every},
                                  {"frame", args->frame},
                                  {"smooth_s", args->smooth_s}}
                       .dump();
          r.answer_class = "ILLUM";
          r.count = args->count;
          r.timeout = std::chrono::milliseconds(0);  // reports may be far apart
          r.json_lines = args->json;
          return probeless::publish::run_client_request(
              probeless::publish::client_endpoint(args->socket, args->tcp), r, std::cout, std::cerr);
        });
      });
    }};

}  // namespace
