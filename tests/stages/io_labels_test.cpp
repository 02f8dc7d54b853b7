// IPA label files and their rasterisation.
#include "io/input_error.h"
#include "io/labels.h"
#include "io_test_util.h"

#include <gmock/gmock.h>

namespace dirtflow::stages {
namespace {
using testing::expect_error;
using testing::TempDir;
using testing::write_text;

DirtLabel label(double cx, double cy, double wx, double wy, double hx, double hy,
                std::string text) {
  DirtLabel l;
  l.centre = {cx, cy, 0};
  l.width_end = {wx, wy, 0};
  l.height_end = {hx, hy, 0};
  l.text = std::move(text);
  return l;
}

TEST(IoLabels, WriteReadRoundTripWithSpacesAndSpecialCharacters) {
  TempDir dir;
  const DirtLabels labels = {
      label(1.234, -0.5, 1.254, -0.5, 1.234, -0.47, "green paper snippet"),
      label(0.1 / 3, 2.0 / 7, 0.1, 0.3, 0.02, 0.35, "fuzz & \"crumbs\" <big>"),
      label(-3, 4, -2.9, 4, -3, 4.2, "")};
  write_labels(dir / "labels.xml", labels);
  EXPECT_EQ(read_labels(dir / "labels.xml"), labels);  // exact: numbers round-trip
}

TEST(IoLabels, ReadsLenientlyAcrossImageBlocks) {
  TempDir dir;
  write_text(
      dir / "scene.xml",
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<tagset>\n<image>\n <imageName>labeling image</imageName>\n"
      "<taggedRectangles>\n"
      "<taggedRectangle center_x=\"1.234\" center_y=\"-0.5\" center_z=\"0\" width_x=\"1.254\" width_y=\"-0.5\" "
      "width_z=\"0\" height_x=\"1.234\" height_y=\"-0.47\" height_z=\"0\" text=\"green paper snippet\" />\n"
      "</taggedRectangles>\n</image>\n<image>\n<taggedRectangles>\n"
      "<taggedRectangle   text = 'pencil lead & clip'  height_z=\"0\"\n   height_y=\" 2.5 \" height_x=\"1\" "
      "width_z=\"0\" width_y=\"2\" width_x=\"1.5\" center_z=\"0\" center_y=\"2\" center_x=\"1\" extra=\"x\"/>\n"
      "</taggedRectangles>\n</image>\n</tagset>\n");
  const DirtLabels l = read_labels(dir / "scene.xml");
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0], label(1.234, -0.5, 1.254, -0.5, 1.234, -0.47, "green paper snippet"));
  EXPECT_EQ(l[1], label(1, 2, 1.5, 2, 1, 2.5, "pencil lead & clip"));
  const auto corners = l[1].corners();
  EXPECT_EQ(corners[0], Eigen::Vector3d(0.5, 1.5, 0));
  EXPECT_EQ(corners[2], Eigen::Vector3d(1.5, 2.5, 0));
}

TEST(IoLabels, MalformedRectanglesFailWithFileAndLine) {
  TempDir dir;
  const std::string f = (dir / "bad.xml").string();
  write_text(
      dir / "bad.xml",
      "<tagset>\n<image>\n<taggedRectangles>\n"
      "<taggedRectangle center_x=\"1\" center_y=\"2\" center_z=\"0\" width_x=\"1.5\" width_y=\"2\" "
      "width_z=\"0\" height_x=\"1\" height_z=\"0\" text=\"no height_y\" />\n</taggedRectangles>\n</image>\n</tagset>\n");
  expect_error<InputError>([&] { read_labels(dir / "bad.xml"); },
                           f + ":4: ", "lacks attribute 'height_y'");
  write_text(
      dir / "bad.xml",
      "<tagset>\n\n<taggedRectangle center_x=\"1\" center_y=\"two\" center_z=\"0\" width_x=\"1.5\" width_y=\"2\" "
      "width_z=\"0\" height_x=\"1\" height_y=\"2.5\" height_z=\"0\" />\n</tagset>\n");
  expect_error<InputError>([&] { read_labels(dir / "bad.xml"); },
                           f + ":3: ", "'center_y' is not a number");
  write_text(dir / "bad.xml", "<tagset>\n<taggedRectangle center_x=\"1\n");
  expect_error<InputError>([&] { read_labels(dir / "bad.xml"); }, f + ":2: ", "malformed XML");
  expect_error<InputError>([&] { read_labels(dir / "none.xml"); },
                           (dir / "none.xml").string() + ": ", "does not exist");
}

TEST(IoLabels, CommentsEntitiesAndFilesThatAreNoLabelsAtAll) {
  TempDir dir;
  const std::string rect =
      "<taggedRectangle center_x=\"1\" center_y=\"2\" center_z=\"0\" width_x=\"1.5\" "
      "width_y=\"2\" width_z=\"0\" height_x=\"1\" height_y=\"2.5\" height_z=\"0\" ";
  // A rectangle inside a comment is not a label; entities are decoded.
  write_text(dir / "labels.xml", "<tagset><image><taggedRectangles>\n<!-- " + rect +
                                     "text=\"old\" />\n-->\n" + rect +
                                     "text=\"fuzz &lt;big&gt; &amp; &#233;\" />\n"
                                     "</taggedRectangles></image></tagset>\n");
  const DirtLabels l = read_labels(dir / "labels.xml");
  ASSERT_EQ(l.size(), 1u);
  EXPECT_EQ(l[0].text, "fuzz <big> & \xc3\xa9");
  // A clean scene: an empty container, no labels.
  write_text(dir / "clean.xml",
             "<tagset><image><taggedRectangles>\n</taggedRectangles></image></tagset>\n");
  EXPECT_TRUE(read_labels(dir / "clean.xml").empty());
  // Empty, binary, some other XML, a folder: errors naming the file, never "no labels".
  const std::string e = (dir / "labels.xml").string();
  write_text(dir / "labels.xml", "");
  expect_error<InputError>([&] { read_labels(dir / "labels.xml"); }, e + ": ", "empty");
  write_text(dir / "labels.xml", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  expect_error<InputError>([&] { read_labels(dir / "labels.xml"); }, e + ":1: ", "malformed XML");
  write_text(dir / "labels.xml", "<?xml version=\"1.0\"?>\n<map><cell/></map>\n");
  expect_error<InputError>([&] { read_labels(dir / "labels.xml"); },
                           e + ":2: ", "no <taggedRectangles> element");
  std::filesystem::create_directories(dir / "folder.xml");
  expect_error<InputError>([&] { read_labels(dir / "folder.xml"); },
                           (dir / "folder.xml").string() + ": ", "is a folder");
}

TEST(IoLabels, RasteriseFilledAndCross) {
  GridSpec g{Eigen::Vector2d(0, 0), 10, 8, 0.1};
  // Axis-aligned 0.3 m x 0.08 m rectangle centred at (0.5, 0.35): x in [0.35, 0.65], y in
  // [0.31, 0.39] -> cols 3..6, row 3.
  const DirtLabels labels = {label(0.5, 0.35, 0.65, 0.35, 0.5, 0.39, "a")};
  const cv::Mat filled = rasterise_labels(labels, g);
  ASSERT_EQ(filled.type(), CV_32SC1);
  ASSERT_EQ(filled.size(), cv::Size(10, 8));
  cv::Mat expected(8, 10, CV_32SC1, cv::Scalar(0));
  expected(cv::Rect(3, 3, 4, 1)).setTo(1);
  EXPECT_EQ(cv::norm(filled, expected, cv::NORM_INF), 0.0) << filled;
  // Two overlapping labels count twice.
  const cv::Mat twice = rasterise_labels({labels[0], labels[0]}, g);
  EXPECT_EQ(twice.at<int>(3, 4), 2);
  // A 45 degree square of half-diagonal 0.14 at (0.55, 0.55): its corners reach
  // into the 4-neighbours of cell (5, 5) but not the diagonal cells.
  const double h = 0.1;
  const cv::Mat diamond =
      rasterise_labels({label(0.55, 0.55, 0.55 + h, 0.55 + h, 0.55 - h, 0.55 + h, "d")}, g);
  EXPECT_EQ(diamond.at<int>(5, 5), 1);
  EXPECT_EQ(diamond.at<int>(5, 6), 1);
  EXPECT_EQ(diamond.at<int>(4, 5), 1);
  EXPECT_EQ(diamond.at<int>(3, 3), 0);
  EXPECT_EQ(diamond.at<int>(7, 7), 0);
  // Cross: the two axes through the centre only.
  const cv::Mat big =
      rasterise_labels({label(0.55, 0.45, 0.85, 0.45, 0.55, 0.65, "b")}, g, LabelRaster::ipa_cross);
  EXPECT_EQ(cv::countNonZero(big), 7 + 5 - 1);  // cols 2..8 on row 4, rows 2..6 on col 5
  EXPECT_EQ(big.at<int>(4, 2), 1);
  EXPECT_EQ(big.at<int>(6, 5), 1);
  EXPECT_EQ(big.at<int>(6, 6), 0);
  EXPECT_EQ(parse_label_raster("ipa_cross"), LabelRaster::ipa_cross);
  EXPECT_EQ(to_string(LabelRaster::filled), "filled");
  EXPECT_THROW(rasterise_labels(labels, GridSpec{}), std::invalid_argument);
}

TEST(IoLabels, RasteriseLabelsFarLargerOrFartherThanTheGrid) {
  GridSpec g{Eigen::Vector2d(0, 0), 10, 8, 0.1};
  // A 2e8 m cross through cell (5, 4): only the cells inside the grid, in no more time.
  const DirtLabel huge = label(0.55, 0.45, 1e8, 0.45, 0.55, 1e8, "huge");
  const cv::Mat cross = rasterise_labels({huge}, g, LabelRaster::ipa_cross);
  EXPECT_EQ(cv::countNonZero(cross), 10 + 8 - 1);
  EXPECT_EQ(cv::countNonZero(rasterise_labels({huge}, g)), 10 * 8);
  // Far outside the grid, to either side: nothing.
  for (const double x : {-1e12, 1e12})
    for (const LabelRaster mode : {LabelRaster::filled, LabelRaster::ipa_cross})
      EXPECT_EQ(
          cv::countNonZero(rasterise_labels({label(x, x, x + 0.1, x, x, x + 0.1, "far")}, g, mode)),
          0);
  // Finite metres, but more cells than any count holds.
  for (const LabelRaster mode : {LabelRaster::filled, LabelRaster::ipa_cross}) {
    try {
      rasterise_labels({label(0.5, 0.5, 0.6, 0.5, 0.5, 3e55, "pencil")}, g, mode);
      ADD_FAILURE() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("label 'pencil' lies too far from the grid"));
    }
  }
}

TEST(IoLabels, GridCoveringPointsAndLabels) {
  const std::vector<Eigen::Vector2d> pts = {{0.12, -0.31}, {1.01, 0.2}, {std::nan(""), 5.0}};
  const DirtLabels labels = {
      label(2.0, 0.0, 2.1, 0.0, 2.0, 0.1, "x")};  // reaches x 2.1, y -0.1..0.1
  const GridSpec g = grid_covering(pts, labels, 0.05);
  EXPECT_NEAR(g.origin.x(), 0.10, 1e-12);
  EXPECT_NEAR(g.origin.y(), -0.35, 1e-12);
  EXPECT_TRUE(g.cell_of({0.12, -0.31}).has_value());
  EXPECT_TRUE(g.cell_of({2.099, 0.2}).has_value());
  EXPECT_EQ(g.cols, 41);  // 0.10 .. 2.15
  const GridSpec m = grid_covering(pts, {}, 0.05, 0.5);
  EXPECT_TRUE(m.cell_of({-0.37, -0.8}).has_value());
  EXPECT_THROW(grid_covering({}, {}, 0.05), std::invalid_argument);
}

}  // namespace
}  // namespace dirtflow::stages
