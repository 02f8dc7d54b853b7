// Fuzz target: the IPA label file reader (labels.xml, <scene>.xml; tinyxml2).
//
// Bad input must give an InputError naming the file. A file that reads must survive a round
// trip through the writer, and the labels it gives must rasterise (or be refused as not finite,
// rasterise_labels' documented std::invalid_argument) into a small grid.
#include "fuzz_support.h"

#include "io/input_error.h"
#include "io/labels.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

using namespace dirtflow::stages;

void check_round_trip(const DirtLabels& labels) {
  const DirtLabels again = parse_labels(format_labels(labels), "round_trip.xml");
  bool same = again.size() == labels.size();
  for (std::size_t i = 0; same && i < labels.size(); ++i)
    same = again[i].centre == labels[i].centre && again[i].width_end == labels[i].width_end &&
           again[i].height_end == labels[i].height_end && again[i].text == labels[i].text;
  if (!same) {
    std::fprintf(stderr, "labels differ after write_labels + read_labels\n");
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  DirtLabels labels;
  try {
    labels = parse_labels(text, "labels.xml");
  } catch (const InputError& e) {
    dirtflow::fuzz::note_refused(e);
    return 0;
  }
  dirtflow::fuzz::note_read(std::to_string(labels.size()) + " labels");
  check_round_trip(labels);
  GridSpec grid;
  grid.cols = grid.rows = 20;
  grid.cell = 0.05;
  grid.origin = Eigen::Vector2d(-0.5, -0.5);
  for (const LabelRaster mode : {LabelRaster::filled, LabelRaster::ipa_cross}) {
    try {
      rasterise_labels(labels, grid, mode);
    } catch (const std::invalid_argument&) {
      // a label with a non-finite coordinate
    }
  }
  return 0;
}
