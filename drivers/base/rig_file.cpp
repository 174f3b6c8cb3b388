#include "base/rig_file.hpp"

#include "probeless/error.hpp"

#include <fstream>
#include <sstream>

namespace probeless::drivers {

Rig load_rig_file(const std::string& path, const std::string& setting) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot read the rig file (" + setting + ")");
  std::stringstream text;
  text << in.rdbuf();
  return parse_rig_json(text.str(), path);
}

}  // namespace probeless::drivers
