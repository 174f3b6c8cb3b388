#include "aravis/aravis_kind.hpp"

#include "aravis/aravis_settings.hpp"
#include "aravis/aravis_source.hpp"
#include "base/rig_file.hpp"
#include "probeless/recording.hpp"

#include <arv.h>

namespace probeless::drivers {
namespace {

std::vector<std::string> find_cameras() {
  arv_update_device_list();
  std::vector<std::string> found;
  for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
    auto text = [](const char* s) { return std::string(s ? s : "?"); };
    found.push_back(text(arv_get_device_id(i)) + " (" + text(arv_get_device_vendor(i)) + " " +
                    text(arv_get_device_model(i)) + ", serial " + text(arv_get_device_serial_nbr(i)) + ", " +
                    text(arv_get_device_protocol(i)) + " " + text(arv_get_device_address(i)) + ")");
  }
  return found;
}

}  // namespace

SourceKind aravis_source_kind() {
  return SourceKind{
      "aravis", "GigE Vision and USB3 Vision cameras through Aravis ([source.aravis] devices)",
      // --check-config also reads the rig file, so a wrong path shows before the camera is opened.
      [](const toml::table& options, const std::string& file) {
        load_rig_file(parse_aravis_settings(options, file).rig_file, "[source.aravis] rig");
      },
      [](const SourceSpec& spec, const std::string& file, SourceLogFn log) -> std::unique_ptr<FrameSource> {
        AravisSettings settings = parse_aravis_settings(spec.options, file);
        Rig rig = load_rig_file(settings.rig_file, "[source.aravis] rig");
        return std::make_unique<AravisSource>(std::move(settings), std::move(rig), std::move(log));
      },
      find_cameras};
}

}  // namespace probeless::drivers
