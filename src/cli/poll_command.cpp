// probeless poll: print the daemon's current illumination (ILLUM).
#include "cli/commands.hpp"
#include "probeless/client.hpp"
#include "probeless/service_config.hpp"

#include <iostream>

namespace {

struct PollArgs {
  std::string socket = probeless::kDefaultSocketPath, tcp, frame = "enu";
  bool json = false;
  long count = 1;
};

const probeless::cli::Registration reg{
    "poll", [](CLI::App& app) {
      auto args = std::make_shared<PollArgs>();
      CLI::App* sub = app.add_subcommand("poll", "print the current illumination from probelessd");
      sub->add_option("--socket", args->socket, "unix socket of the daemon");
      sub->add_option("--tcp", args->tcp, "HOST:PORT of the daemon (instead of the unix socket)");
      sub->add_option("--frame", args->frame, "enu, yup or camera")
          ->check(CLI::IsMember({"enu", "yup", "camera"}));
      sub->add_flag("--json", args->json, "one compact JSON line per object");
      sub->add_option("--count", args->count, "poll N times, one second apart")->check(CLI::PositiveNumber);
      sub->callback([args] {
        probeless::cli::run_command("poll", [args] {
          probeless::publish::ClientRequest r;
          r.line = R"({"cmd":"poll","frame":")" + args->frame + "\"}";
          r.answer_class = "ILLUM";
          r.count = args->count;
          r.repeat = true;
          r.json_lines = args->json;
          return probeless::publish::run_client_request(
              probeless::publish::client_endpoint(args->socket, args->tcp), r, std::cout, std::cerr);
        });
      });
    }};

}  // namespace
