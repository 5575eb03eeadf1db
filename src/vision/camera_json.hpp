// The one reader and writer of a view's "camera" entry (vision/camera.hpp) at the level of
// parsed JSON, for the view folder's reader and writer (dataset.cpp), which hold the whole file
// as JSON already. Private: the public API speaks JSON text, so that nlohmann-json stays out of
// the installed headers.
#pragma once

#include <nlohmann/json.hpp>

#include "smoothbeta/vision/camera.hpp"

namespace smoothbeta::vision::internal {

// std::invalid_argument naming the key, as parse_view_camera.
ViewCamera camera_from_json(const nlohmann::json& entry);
nlohmann::json camera_to_json(const ViewCamera& camera);

}  // namespace smoothbeta::vision::internal
