// Writes a synthetic scene as a ROS 1 bag with the project's bag writer, for the ROS node's
// integration test and benchmark: 320 x 240 clouds on /cam3d/rgb/points (frame cam3d_link),
// the camera pose on /tf, and the dirt items' centres as "x y" lines in <bag>.items.
//
//   make_scene_bag OUT.bag FRAMES [FRAME_RATE_HZ]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "io/bag.h"
#include "synth/synthetic_scene.h"

int main(int argc, char** argv) {
  using namespace dirtflow;
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT.bag FRAMES [FRAME_RATE_HZ]\n", argv[0]);
    return 2;
  }
  try {
    stages::SynthParams p;
    p.seed = 1;
    p.floor = stages::FloorType::kOffice;
    p.dirt = stages::DirtGroup::kPaper2;
    p.width = 320;  // a quarter of the Kinect's pixels: a short bag, the same geometry
    p.height = 240;
    p.fx = p.fy = 262.5;
    p.cx = 159.5;
    p.cy = 119.5;
    p.frame_count = std::atoi(argv[2]);
    if (argc > 3) p.frame_rate_hz = std::atof(argv[3]);
    p.start_time_s = 1305031102.0;  // a real epoch stamp: tf treats time 0 as "latest"
    p.texture_resolution_m = 0.004;
    const stages::SyntheticScene scene(p);
    stages::BagWriter writer(argv[1]);
    stages::SyntheticFrame f;
    stages::SynthWorkspace ws;
    double last = 0;
    for (int i = 0; i < scene.frame_count(); ++i) {
      scene.render(i, f, ws);
      writer.write_tf("/tf", f.timestamp,
                      {{"map", "cam3d_link", f.timestamp, f.world_from_camera}});
      writer.write_cloud("/cam3d/rgb/points", f.timestamp, f.cloud, "cam3d_link");
      last = f.timestamp;
    }
    // tf past the last cloud, so the last cloud's transform is known to be complete.
    writer.write_tf("/tf", last + 0.01,
                    {{"map", "cam3d_link", last + 0.01, scene.pose(scene.frame_count() - 1)}});
    writer.close();
    std::ofstream items(std::string(argv[1]) + ".items");
    items.precision(9);
    for (const auto& label : scene.labels())
      items << label.centre.x() << " " << label.centre.y() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_scene_bag: %s\n", e.what());
    return 1;
  }
}
