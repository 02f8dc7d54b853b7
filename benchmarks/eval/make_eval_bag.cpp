// Writes a synthetic scene as a recorded bag for `dirtflow eval --input`: Kinect-sized clouds
// (640 x 480) on /cam3d/rgb/points with the camera pose on /tf, chunks compressed as asked
// (bz2 like the IPA database's bags), the ground truth beside it as <bag stem>.xml, and the
// centre of the scene's floor printed, for the source's grid_offset. Used to measure what
// reading a scene once for all graph variants saves (benchmarks/results/eval_shards).
//
//   make_eval_bag OUT.bag FRAMES [none|bz2|lz4]   # prints: grid_offset=[x, y]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include "io/bag.h"
#include "io/labels.h"
#include "synth/synthetic_scene.h"

int main(int argc, char** argv) {
  using namespace dirtflow;
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s OUT.bag FRAMES [none|bz2|lz4]\n", argv[0]);
    return 2;
  }
  const auto compression = stages::parse_bag_compression(argc > 3 ? argv[3] : "bz2");
  const int frames = std::atoi(argv[2]);
  if (!compression || frames <= 0) {
    std::fprintf(stderr, "%s: FRAMES must be positive and the compression none, bz2 or lz4\n",
                 argv[0]);
    return 2;
  }
  try {
    stages::SynthParams p;
    p.seed = 1;
    p.floor = stages::FloorType::kOffice;
    p.dirt = stages::DirtGroup::kPaper2;
    p.frame_count = frames;
    p.start_time_s = 1305031102.0;  // a real epoch stamp, as in a recording
    const stages::SyntheticScene scene(p);
    stages::BagWriter writer(argv[1], *compression);
    stages::SyntheticFrame f;
    stages::SynthWorkspace ws;
    for (int i = 0; i < scene.frame_count(); ++i) {
      scene.render(i, f, ws);
      writer.write_tf("/tf", f.timestamp,
                      {{"map", "cam3d_link", f.timestamp, f.world_from_camera}});
      writer.write_cloud("/cam3d/rgb/points", f.timestamp, f.cloud, "cam3d_link");
    }
    // tf past the last cloud, so that the last cloud's pose is known to be complete.
    const double end = scene.timestamp(scene.frame_count() - 1) + 0.01;
    writer.write_tf("/tf", end, {{"map", "cam3d_link", end, scene.pose(scene.frame_count() - 1)}});
    writer.close();
    std::filesystem::path labels(argv[1]);
    stages::write_labels(labels.replace_extension(".xml"), scene.labels());
    const stages::GridSpec grid = scene.grid();
    std::printf("grid_offset=[%.3f, %.3f]\n", grid.origin.x() + grid.cols * grid.cell / 2,
                grid.origin.y() + grid.rows * grid.cell / 2);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_eval_bag: %s\n", e.what());
    return 1;
  }
}
