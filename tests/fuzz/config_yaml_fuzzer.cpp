// Fuzz target: the settings files of a sequence folder, camera.yaml and scene.yaml (yaml-cpp).
// Each input is read as both. Bad input must give an InputError naming the file.
#include "fuzz_support.h"

#include "io/config_files.h"
#include "io/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dirtflow::stages;
  const auto camera = dirtflow::fuzz::write_input("camera.yaml", data, size);
  try {
    const CameraConfig c = read_camera_yaml(camera);
    dirtflow::fuzz::note_read("camera " + std::to_string(c.intrinsics.width) + "x" +
                              std::to_string(c.intrinsics.height));
  } catch (const InputError& e) {
    dirtflow::fuzz::note_refused(e);
  }
  const auto scene = dirtflow::fuzz::write_input("scene.yaml", data, size);
  try {
    const SceneInfo s = read_scene_yaml(scene);
    dirtflow::fuzz::note_read("scene floor '" + s.floor + "' dirt '" + s.dirt + "'" +
                              (s.grid ? " with a grid" : ""));
  } catch (const InputError& e) {
    dirtflow::fuzz::note_refused(e);
  }
  return 0;
}
