#include "cli/commands.hpp"

#include "probeless/error.hpp"
#include "probeless/exit_codes.hpp"

#include <algorithm>
#include <exception>
#include <iostream>

namespace probeless::cli {

std::vector<std::pair<std::string, Registrar>>& registry() {
  static std::vector<std::pair<std::string, Registrar>> r;
  return r;
}

Registration::Registration(std::string name, Registrar add) {
  registry().emplace_back(std::move(name), std::move(add));
}

int& exit_code() {
  static int code = 0;
  return code;
}

void run_command(const std::string& name, const std::function<int()>& body) {
  try {
    exit_code() = body();
  } catch (const InputError& e) {
    // A recording, truth or config file that is missing or malformed.
    std::cerr << "probeless " << name << ": " << e.what() << "\n";
    exit_code() = kExitNoInput;
  } catch (const std::exception& e) {
    std::cerr << "probeless " << name << ": " << e.what() << "\n";
    exit_code() = 1;
  }
}

}  // namespace probeless::cli
