// Fuzz target: the ROS 1 bag reader (rosbag v2 format, through Debian's rosbag_storage), with
// the reader's default topics (/cam3d/rgb/points, /tf, map frame "map"). The whole bag is read.
// Bad input (not a bag, truncated, bad records, clouds of the wrong layout, a tf tree without
// the map) must give an InputError naming the bag.
#include "fuzz_support.h"

#include "io/bag.h"
#include "io/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dirtflow::stages;
  const auto path = dirtflow::fuzz::write_input("scene.bag", data, size);
  try {
    BagReader reader(path);
    RgbdSample sample;
    while (reader.next(sample)) {
    }
    dirtflow::fuzz::note_read(reader.report().summary());
  } catch (const InputError& e) {
    dirtflow::fuzz::note_refused(e);
  }
  return 0;
}
