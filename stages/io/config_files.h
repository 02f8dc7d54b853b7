// The small YAML files of a sequence folder (docs/formats.md sections 1 and 4).
//
// camera.yaml: width, height, fx, fy, cx, cy, depth_scale; every key required, a
// missing or malformed one is an InputError naming the file, line and key.
// scene.yaml (optional): floor, dirt, grid {origin: [x, y], size: [cols, rows], cell}.
// Without it, floor and dirt come from a scene name "<floor>-<dirt>".
#pragma once

#include "common/grid_spec.h"

#include <dirtflow/rgbd.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace dirtflow::stages {

struct CameraConfig {
  CameraIntrinsics intrinsics;  ///< pixels
  double depth_scale = 5000.0;  ///< depth units per metre (TUM: 5000 = 0.2 mm per unit)
};

struct SceneInfo {
  std::string name;              ///< scene name (folder or bag stem), may be empty
  std::string floor;             ///< floor type ("carpet", ...), empty when unknown
  std::string dirt;              ///< dirt group ("paper1", "clean", ...), empty when unknown
  std::optional<GridSpec> grid;  ///< evaluation grid when the scene names one
};

/// Reads camera.yaml. Throws InputError("path:line: ...") on a missing/malformed key.
CameraConfig read_camera_yaml(const std::filesystem::path& path);
/// Writes camera.yaml atomically.
void write_camera_yaml(const std::filesystem::path& path, const CameraConfig& camera);

/// Reads scene.yaml; the name is left empty (the caller knows it). Keys are optional,
/// but a key that is present must be well formed.
SceneInfo read_scene_yaml(const std::filesystem::path& path);
/// Writes scene.yaml atomically (floor, dirt and grid when set).
void write_scene_yaml(const std::filesystem::path& path, const SceneInfo& scene);

/// "carpet-food" -> {name, floor "carpet", dirt "food"}; other names give empty floor/dirt.
SceneInfo scene_info_from_name(std::string_view name);

/// Shortest decimal text that reads back as exactly `value` (std::to_chars).
std::string format_double(double value);

}  // namespace dirtflow::stages
