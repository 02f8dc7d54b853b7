// The 2012 IPA database index (dirt_database.txt, docs/formats.md section 5):
//   line 1: folder holding <scene>.bag and <scene>.xml (relative: to the index's folder)
//   line 2: number of scenes
//   then "scene ox oy" per scene (grid offset in metres); the scene may be a sequence
//   folder path instead, and may contain spaces (the last two tokens are the offset).
// Blank lines and '#' lines are ignored. A count that does not match, a malformed
// line or a missing bag/folder is an InputError "index:line: ...".
#pragma once

#include "common/grid_spec.h"

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace dirtflow::stages {

struct IndexEntry {
  std::string name;              ///< scene name (bag stem or folder name)
  std::filesystem::path path;    ///< the bag file or the sequence folder
  std::filesystem::path labels;  ///< <scene>.xml or <folder>/labels.xml (may not exist)
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  ///< grid offset, world x, y (m)
  int line = 0;                                      ///< line in the index file
};

struct DatabaseIndexOptions {
  bool require_existing = true;  ///< each entry's bag or folder must exist
};

std::vector<IndexEntry> read_database_index(const std::filesystem::path& path,
                                            const DatabaseIndexOptions& options = {});

/// The 2012 tool's grid: 10 m x 10 m centred on the offset, 5 cm cells (200 x 200).
GridSpec grid_for_index_entry(const IndexEntry& entry, double size_m = 10.0, double cell_m = 0.05);

}  // namespace dirtflow::stages
