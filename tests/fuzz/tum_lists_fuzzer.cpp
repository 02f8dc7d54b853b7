// Fuzz target: the list files of a TUM sequence folder, rgb.txt / depth.txt
// (read_timestamp_list) and groundtruth.txt (read_trajectory). Each input is read as both.
// Bad input must give an InputError naming the file and line. A trajectory that reads is also
// asked for poses (pose_at) before, inside and after its span.
#include "fuzz_support.h"

#include "io/input_error.h"
#include "io/sequence_folder.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dirtflow::stages;
  const auto list = dirtflow::fuzz::write_input("rgb.txt", data, size);
  try {
    dirtflow::fuzz::note_read(std::to_string(read_timestamp_list(list).size()) + " list entries");
  } catch (const InputError& e) {
    dirtflow::fuzz::note_refused(e);
  }
  const auto trajectory_file = dirtflow::fuzz::write_input("groundtruth.txt", data, size);
  std::vector<TimedPose> trajectory;
  try {
    trajectory = read_trajectory(trajectory_file);
    dirtflow::fuzz::note_read(std::to_string(trajectory.size()) + " poses");
  } catch (const InputError& e) {
    dirtflow::fuzz::note_refused(e);
    return 0;
  }
  if (trajectory.empty()) return 0;
  const double first = trajectory.front().timestamp, last = trajectory.back().timestamp;
  for (const double t : {first - 1.0, first, 0.5 * (first + last), last, last + 1.0}) {
    const auto pose = pose_at(trajectory, t, 0.02);
    if (pose && !pose->matrix().allFinite()) {
      std::fprintf(stderr, "pose_at(%.17g) is not finite\n", t);
      std::abort();
    }
  }
  return 0;
}
