// probelessd's entry point (probelessd_main.cpp only calls this); see
// docs/service.md for the options and the signals.
#pragma once

namespace probeless::service {

int run_probelessd(int argc, char** argv);

}  // namespace probeless::service
