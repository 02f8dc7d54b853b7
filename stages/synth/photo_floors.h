// The catalogue of photographic floor textures (stages/synth/photo_floors.yaml): which image,
// how large it is on the floor, what kind of floor it stands for, and whether it is a tuning
// or a test texture. The images themselves live under a textures folder that
// `scripts/setup.sh textures` fills from Debian packages (default data/textures).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "synth/synth_params.h"

namespace dirtflow::stages {

struct PhotoFloor {
  std::string name;             ///< unique, e.g. "wood-gimp-wood1"
  std::string kind;             ///< wood, tile, stone, carpet, concrete (the per-floor summary key)
  std::string set;              ///< "tune" or "test"
  std::filesystem::path image;  ///< absolute or relative to the current folder
  double width_m = 0.5;         ///< physical width of the whole image (m)
  FloorType material = FloorType::kOffice;  ///< gloss and shading of this built-in floor
};

/// Reads the catalogue; relative image paths are resolved against `textures_dir`. Throws
/// std::invalid_argument naming the file (and line) for a missing file, a bad entry, a
/// duplicate name or an image in both sets; does not open the images.
std::vector<PhotoFloor> load_photo_floors(const std::filesystem::path& catalogue,
                                          const std::filesystem::path& textures_dir);

/// The entries of one set ("tune", "test" or "all"). Throws std::invalid_argument for another
/// set name.
std::vector<PhotoFloor> photo_floor_set(const std::vector<PhotoFloor>& floors,
                                        const std::string& set);

/// SynthParams for a scene on `floor`: material, image, size.
void apply_photo_floor(const PhotoFloor& floor, SynthParams& params);

}  // namespace dirtflow::stages
