// Internal: the wire forms of the scene model for the HTTP endpoint.
#pragma once

#include "probeless/publish.hpp"
#include "probeless/scene_model.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace probeless::publish {

// {"class":"SCENE", ...}: mesh, camera and pose in `frame` (enu or yup).
// `light` is the estimate the albedo was computed under.
nlohmann::json scene_json(const SceneModel& model, const SceneSnapshot& snapshot, const Illumination& light,
                          VectorFrame frame);
// The image-sized albedo map (SceneModel::albedo_image) as an RGBA PNG:
// sRGB-encoded albedo / albedo_scale(model), alpha 0 where there is no surface.
std::string albedo_png(const SceneModel& model);
// What the PNG's values are multiplied by: the largest albedo there, at least 1.
double albedo_scale(const SceneModel& model);
// The left frame as a JPEG (8-bit; 16-bit images are scaled down).
std::string frame_jpeg(const SceneSnapshot& snapshot, int quality = 92);

}  // namespace probeless::publish
