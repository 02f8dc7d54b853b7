// The photographic floor catalogue (stages/synth/photo_floors.yaml) and its reader.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "synth/photo_floors.h"

namespace dirtflow::stages {
namespace {

namespace fs = std::filesystem;

TEST(PhotoFloors, TheShippedCatalogueSplitsEveryKindAndNeverSharesAnImage) {
  const auto floors =
      load_photo_floors(fs::path(DIRTFLOW_SOURCE_DIR) / "stages/synth/photo_floors.yaml", "tex");
  std::map<std::string, std::set<std::string>> sets_of_kind;
  std::map<fs::path, std::string> set_of_image;
  for (const PhotoFloor& f : floors) {
    sets_of_kind[f.kind].insert(f.set);
    const auto [it, fresh] = set_of_image.emplace(f.image, f.set);
    EXPECT_TRUE(fresh) << f.image << " listed twice";
    EXPECT_EQ(f.image.parent_path().parent_path(), fs::path("tex")) << f.name;
  }
  EXPECT_EQ(sets_of_kind.size(), 5u);  // wood, tile, stone, carpet, concrete
  for (const auto& [kind, sets] : sets_of_kind)
    EXPECT_EQ(sets, (std::set<std::string>{"test", "tune"})) << kind;
  EXPECT_EQ(photo_floor_set(floors, "tune").size() + photo_floor_set(floors, "test").size(),
            floors.size());
  EXPECT_THROW(photo_floor_set(floors, "train"), std::invalid_argument);
}

TEST(PhotoFloors, BadCataloguesAreNamedWithTheirLine) {
  const fs::path file =
      fs::temp_directory_path() / ("photo_floors_" + std::to_string(getpid()) + ".yaml");
  auto error_of = [&](const std::string& yaml) -> std::string {
    std::ofstream(file) << yaml;
    try {
      load_photo_floors(file, "tex");
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string a =
      "  - {name: a, kind: wood, set: tune, file: x.jpg, width_m: 0.3, material: office}\n";
  EXPECT_NE(error_of("textures:\n" + a + a).find(":3: texture name 'a' appears twice"),
            std::string::npos);
  EXPECT_NE(
      error_of(
          "textures:\n" + a +
          "  - {name: b, kind: wood, set: test, file: x.jpg, width_m: 0.3, material: office}\n")
          .find("'x.jpg' is in both the tune and the test set"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          "textures:\n  - {name: a, kind: wood, set: both, file: x.jpg, width_m: 0.3, material: office}\n")
          .find("set must be tune or test"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          "textures:\n  - {name: a, kind: wood, set: tune, file: x.jpg, width_m: 0, material: office}\n")
          .find("width_m must be in"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          "textures:\n  - {name: a, kind: wood, set: tune, file: x.jpg, width_m: 0.3, material: marble}\n")
          .find("unknown material 'marble'"),
      std::string::npos);
  EXPECT_NE(error_of("textures: []\n").find("non-empty list"), std::string::npos);
  fs::remove(file);
  EXPECT_NE(error_of("").find("non-empty list"), std::string::npos);
  fs::remove(file);
}

}  // namespace
}  // namespace dirtflow::stages
