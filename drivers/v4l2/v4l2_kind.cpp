#include "v4l2/v4l2_kind.hpp"

#include "base/rig_file.hpp"
#include "probeless/recording.hpp"
#include "v4l2/v4l2_source.hpp"

#include <algorithm>
#include <filesystem>

namespace probeless::drivers {
namespace {

std::vector<std::string> video_devices() {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec))
    if (entry.path().filename().string().rfind("video", 0) == 0) found.push_back(entry.path().string());
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace

SourceKind v4l2_source_kind() {
  return SourceKind{
      "v4l2",
      "V4L2 (UVC) cameras: one device with side by side views, or two ([source.v4l2] device or devices)",
      [](const toml::table& options, const std::string& file) {
        load_rig_file(parse_v4l2_settings(options, file).rig_file, "[source.v4l2] rig");
      },
      [](const SourceSpec& spec, const std::string& file, SourceLogFn log) -> std::unique_ptr<FrameSource> {
        V4l2Settings settings = parse_v4l2_settings(spec.options, file);
        Rig rig = load_rig_file(settings.rig_file, "[source.v4l2] rig");
        return std::make_unique<V4l2Source>(std::move(settings), std::move(rig), std::move(log));
      },
      video_devices};
}

}  // namespace probeless::drivers
