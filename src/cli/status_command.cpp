// probeless status: print the daemon's STATUS (source state, fps, latency, drops, clients).
#include "cli/commands.hpp"
#include "probeless/client.hpp"
#include "probeless/service_config.hpp"

#include <iostream>

namespace {

struct StatusArgs {
  std::string socket = probeless::kDefaultSocketPath, tcp;
  bool json = false;
  long count = 1;
};

const probeless::cli::Registration reg{
    "status", [](CLI::App& app) {
      auto args = std::make_shared<StatusArgs>();
      CLI::App* sub = app.add_subcommand("status", "print the status of probelessd");
      sub->add_option("--socket", args->socket, "unix socket of the daemon");
      sub->add_option("--tcp", args->tcp, "HOST:PORT of the daemon (instead of the unix socket)");
      sub->add_flag("--json", args->json, "one compact JSON line per object");
      sub->add_option("--count", args->count, "ask N times, one second apart")->check(CLI::PositiveNumber);
      sub->callback([args] {
        probeless::cli::run_command("status", [args] {
          probeless::publish::ClientRequest r;
          r.line = R"({"cmd":"status"})";
          r.answer_class = "STATUS";
          r.count = args->count;
          r.repeat = true;
          r.json_lines = args->json;
          return probeless::publish::run_client_request(
              probeless::publish::client_endpoint(args->socket, args->tcp), r, std::cout, std::cerr);
        });
      });
    }};

}  // namespace
