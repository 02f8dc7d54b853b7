#include "synth/photo_floors.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace dirtflow::stages {

namespace fs = std::filesystem;

namespace {

std::string where(const fs::path& file, const YAML::Node& node) {
  return file.string() + ":" + std::to_string(node.Mark().line + 1);
}

std::string required_string(const fs::path& file, const YAML::Node& entry, const char* key) {
  const YAML::Node v = entry[key];
  if (!v || !v.IsScalar() || v.Scalar().empty())
    throw std::invalid_argument(where(file, entry) + ": photo floor entry needs '" + key + "'");
  return v.Scalar();
}

}  // namespace

std::vector<PhotoFloor> load_photo_floors(const fs::path& catalogue, const fs::path& textures_dir) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(catalogue.string());
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument(catalogue.string() + ": cannot read the photo floor catalogue");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(catalogue.string() + ":" + std::to_string(e.mark.line + 1) + ": " +
                                e.msg);
  }
  const YAML::Node list = root["textures"];
  if (!list || !list.IsSequence() || list.size() == 0)
    throw std::invalid_argument(catalogue.string() + ": needs a non-empty list 'textures'");
  std::vector<PhotoFloor> out;
  std::set<std::string> names;
  std::map<std::string, std::string> set_of_image;
  for (const YAML::Node& entry : list) {
    if (!entry.IsMap())
      throw std::invalid_argument(where(catalogue, entry) + ": a texture entry must be a map");
    PhotoFloor f;
    f.name = required_string(catalogue, entry, "name");
    f.kind = required_string(catalogue, entry, "kind");
    f.set = required_string(catalogue, entry, "set");
    const std::string file = required_string(catalogue, entry, "file");
    f.image = fs::path(file).is_absolute() ? fs::path(file) : textures_dir / file;
    const std::string material = required_string(catalogue, entry, "material");
    const auto parsed = parse_floor_type(material);
    if (!parsed)
      throw std::invalid_argument(where(catalogue, entry) + ": unknown material '" + material +
                                  "' (carpet, corridor, kitchen, linoleum, office)");
    f.material = *parsed;
    try {
      f.width_m = entry["width_m"].as<double>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(where(catalogue, entry) + ": width_m must be a number (m)");
    }
    if (!(f.width_m >= 0.01 && f.width_m <= 20.0))
      throw std::invalid_argument(where(catalogue, entry) + ": width_m must be in 0.01 .. 20 m");
    if (f.set != "tune" && f.set != "test")
      throw std::invalid_argument(where(catalogue, entry) + ": set must be tune or test, got '" +
                                  f.set + "'");
    if (!names.insert(f.name).second)
      throw std::invalid_argument(where(catalogue, entry) + ": texture name '" + f.name +
                                  "' appears twice");
    const auto [it, fresh] = set_of_image.emplace(file, f.set);
    if (!fresh && it->second != f.set)
      throw std::invalid_argument(where(catalogue, entry) + ": image '" + file +
                                  "' is in both the tune and the test set");
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<PhotoFloor> photo_floor_set(const std::vector<PhotoFloor>& floors,
                                        const std::string& set) {
  if (set != "tune" && set != "test" && set != "all")
    throw std::invalid_argument("photo floor set must be tune, test or all, got '" + set + "'");
  std::vector<PhotoFloor> out;
  for (const PhotoFloor& f : floors)
    if (set == "all" || f.set == set) out.push_back(f);
  return out;
}

void apply_photo_floor(const PhotoFloor& floor, SynthParams& params) {
  params.floor = floor.material;
  params.floor_image_path = floor.image.string();
  params.floor_image_tile_m = floor.width_m;
}

}  // namespace dirtflow::stages
