// probelessd's config file as TOML text, through what start-up and
// --check-config apply to it: the TOML parser, parse_service_config, and the
// [pipeline] tables (parse_pipeline_config, then validate() as
// check_pipeline_config does). Bad input must end in a toml::parse_error or
// an InputError; any other exception escapes and is reported as a crash.
#include "probeless/pipeline_config.hpp"
#include "probeless/service_config.hpp"

#include <toml++/toml.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string file = "fuzz.toml";
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error&) {
    return 0;
  }
  try {
    const probeless::ServiceConfig config = probeless::parse_service_config(root, file);
    probeless::PipelineConfig pipeline = probeless::parse_pipeline_config(config.root, file);
    if (config.site.magnetic_declination_deg)
      pipeline.north_offset_deg = *config.site.magnetic_declination_deg;
    probeless::validate(pipeline);
  } catch (const probeless::InputError&) {
  } catch (const std::invalid_argument&) {  // validate(): a knob out of range
  }
  return 0;
}
