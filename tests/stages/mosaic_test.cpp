#include "mosaic/floor_mosaic.h"
#include "mosaic/map_picture.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ds = dirtflow::stages;

namespace {

// Camera 1 m above world (x, y) looking straight down; 100 x 100 px bird's-eye view at 100 px/m.
// Bird's-eye column u_B <-> world x = x0 + (u_B - 50) / 100; row v_B <-> world y = y0 - (v_B - 50)
// / 100.
ds::BirdseyeMapping looking_down(double x, double y) {
  ds::BirdseyeMapping m;
  m.plane_origin = Eigen::Vector3d(0, 0, 1.0);
  m.pixels_per_metre = 100.0;
  m.size = {100, 100};
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  m.world_from_camera.linear() = r;
  m.world_from_camera.translation() = Eigen::Vector3d(x, y, 1.0);
  return m;
}

// Left half (u_B < 50) blue, right half red.
cv::Mat halves() {
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(255, 0, 0));
  img(cv::Rect(50, 0, 50, 100)).setTo(cv::Scalar(0, 0, 255));
  return img;
}

ds::GridSpec two_metres() {
  ds::GridSpec g;
  g.origin = {0, 0};
  g.cols = 40;
  g.rows = 40;
  g.cell = 0.05;
  return g;
}

ds::FloorMosaicParams fixed() {
  ds::FloorMosaicParams p;
  p.grow_to_fit = false;
  p.extent = two_metres();
  return p;
}

}  // namespace

TEST(FloorMosaic, WarpsIntoWorldPosition) {
  ds::FloorMosaic mosaic(fixed());
  ASSERT_EQ(mosaic.size(), cv::Size(200, 200));
  ASSERT_EQ(mosaic.add(halves(), {}, looking_down(1.0, 1.0)), "");
  const cv::Mat img = mosaic.image();
  // Mosaic px (u, v) <-> world ((u + 0.5) / 100, (v + 0.5) / 100) <-> bird's-eye (u - 49.5, 149.5 -
  // v).
  EXPECT_EQ(img.at<cv::Vec3b>(100, 120), cv::Vec3b(0, 0, 255));  // world x 1.205: red half
  EXPECT_EQ(img.at<cv::Vec3b>(100, 80), cv::Vec3b(255, 0, 0));   // world x 0.805: blue half
  // Coverage: bird's-eye columns fully inside [0, 99] -> mosaic u in 50 ... 148.
  EXPECT_EQ(mosaic.coverage().at<uchar>(100, 50), 255);
  EXPECT_EQ(mosaic.coverage().at<uchar>(100, 148), 255);
  EXPECT_EQ(mosaic.coverage().at<uchar>(100, 49), 0);
  EXPECT_EQ(mosaic.coverage().at<uchar>(100, 149), 0);
  EXPECT_EQ(mosaic.coverage().at<uchar>(10, 10), 0);
  EXPECT_EQ(img.at<cv::Vec3b>(10, 10), cv::Vec3b(0, 0, 0));
}

TEST(FloorMosaic, ValidMaskAndBlending) {
  cv::Mat valid(100, 100, CV_8UC1, cv::Scalar(0));
  valid(cv::Rect(50, 0, 50, 100)).setTo(1);  // only the red half is floor
  ds::FloorMosaic latest(fixed());
  latest.add(halves(), valid, looking_down(1.0, 1.0));
  EXPECT_EQ(latest.coverage().at<uchar>(100, 80), 0);
  EXPECT_EQ(latest.coverage().at<uchar>(100, 120), 255);

  auto p = fixed();
  p.blend = ds::MosaicBlend::average;
  ds::FloorMosaic avg(p);
  avg.add(cv::Mat(100, 100, CV_8UC3, cv::Scalar(100, 100, 100)), {}, looking_down(1, 1));
  avg.add(cv::Mat(100, 100, CV_8UC3, cv::Scalar(200, 200, 200)), {}, looking_down(1, 1));
  EXPECT_EQ(avg.image().at<cv::Vec3b>(100, 100), cv::Vec3b(150, 150, 150));
  ds::FloorMosaic last(fixed());
  last.add(cv::Mat(100, 100, CV_8UC3, cv::Scalar(100, 100, 100)), {}, looking_down(1, 1));
  last.add(cv::Mat(100, 100, CV_8UC3, cv::Scalar(200, 200, 200)), {}, looking_down(1, 1));
  EXPECT_EQ(last.image().at<cv::Vec3b>(100, 100), cv::Vec3b(200, 200, 200));
  EXPECT_EQ(ds::parse_mosaic_blend("average"), ds::MosaicBlend::average);
  EXPECT_EQ(ds::to_string(ds::MosaicBlend::latest), "latest");
  EXPECT_FALSE(ds::parse_mosaic_blend("max").has_value());
}

TEST(FloorMosaic, GrowthKeepsContent) {
  ds::FloorMosaic mosaic;  // grows from empty
  ASSERT_EQ(mosaic.add(halves(), {}, looking_down(1.0, 1.0)), "");
  auto at_world = [&](double x, double y) {
    const int u = static_cast<int>((x - mosaic.origin().x()) * 100);
    const int v = static_cast<int>((y - mosaic.origin().y()) * 100);
    return mosaic.image().at<cv::Vec3b>(v, u);
  };
  EXPECT_EQ(at_world(1.2, 1.0), cv::Vec3b(0, 0, 255));
  const cv::Size before = mosaic.size();
  ASSERT_EQ(
      mosaic.add(cv::Mat(100, 100, CV_8UC3, cv::Scalar(0, 255, 0)), {}, looking_down(-2.0, 4.0)),
      "");
  EXPECT_GT(mosaic.size().width, before.width);
  EXPECT_GT(mosaic.size().height, before.height);
  EXPECT_EQ(at_world(1.2, 1.0), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(at_world(0.8, 1.0), cv::Vec3b(255, 0, 0));
  EXPECT_EQ(at_world(-2.0, 4.0), cv::Vec3b(0, 255, 0));
}

TEST(FloorMosaic, BadInput) {
  ds::FloorMosaic mosaic(fixed());
  EXPECT_NE(mosaic.add(cv::Mat(), {}, looking_down(1, 1)), "");
  EXPECT_NE(mosaic.add(cv::Mat(50, 50, CV_8UC3), {}, looking_down(1, 1)), "");
  EXPECT_NE(mosaic.add(halves(), cv::Mat(10, 10, CV_8UC1), looking_down(1, 1)), "");
  auto m = looking_down(1, 1);
  m.world_from_camera.translation().y() = NAN;
  EXPECT_NE(mosaic.add(halves(), {}, m), "");
  ds::FloorMosaicParams p;
  p.pixels_per_metre = 0;
  EXPECT_NE(p.validate().find("pixels_per_metre"), std::string::npos);
  EXPECT_THROW(ds::FloorMosaic{p}, std::invalid_argument);
  ds::FloorMosaicParams small;
  small.max_extent_m = 5;
  ds::FloorMosaic limited(small);
  EXPECT_EQ(limited.add(halves(), {}, looking_down(1, 1)), "");
  EXPECT_NE(limited.add(halves(), {}, looking_down(100, 1)).find("max_extent_m"),
            std::string::npos);
}

TEST(MapPicture, ColoursAtDirtyCellLabelAndUnobserved) {
  ds::DirtMapParams mp;
  mp.grow_to_fit = false;
  mp.grid = two_metres();
  ds::DirtMap map(mp);
  ds::WorldDetection d;
  d.centre = {1.025, 1.025, 0};
  d.corners = {Eigen::Vector3d(1.01, 1.01, 0), Eigen::Vector3d(1.04, 1.01, 0),
               Eigen::Vector3d(1.04, 1.04, 0), Eigen::Vector3d(1.01, 1.04, 0)};
  const cv::Mat valid(100, 100, CV_8UC1, cv::Scalar(255));
  ASSERT_TRUE(map.add_frame({d}, looking_down(1, 1), valid).ok);
  ASSERT_EQ(map.dirty().at<uchar>(20, 20), 255);
  ds::FloorMosaic mosaic(fixed());
  mosaic.add(cv::Mat(100, 100, CV_8UC3, cv::Scalar(128, 128, 128)), valid, looking_down(1, 1));

  ds::DirtLabel label;
  label.centre = {1.55, 1.55, 0};
  label.width_end = {1.6, 1.55, 0};
  label.height_end = {1.55, 1.6, 0};

  ds::MapPictureOptions o;
  o.north_up = false;
  o.legend = false;
  const cv::Mat pic = ds::render_map_picture(mosaic, map, {label}, o);
  ASSERT_EQ(pic.size(), cv::Size(200, 200));
  ASSERT_EQ(pic.type(), CV_8UC3);
  // Dirty cell (20, 20) covers picture px 100 ... 104: red.
  const cv::Vec3b dirty = pic.at<cv::Vec3b>(102, 102);
  EXPECT_GT(dirty[2], 150);
  EXPECT_LT(dirty[1], 100);
  EXPECT_LT(dirty[0], 100);
  // Label edge y = 1.5 m, x 1.5 ... 1.6 m -> row 150, columns 150 ... 160: green.
  EXPECT_EQ(pic.at<cv::Vec3b>(150, 155), cv::Vec3b(0, 200, 0));
  // Observed clean floor keeps the mosaic colour.
  EXPECT_EQ(pic.at<cv::Vec3b>(127, 127), cv::Vec3b(128, 128, 128));
  // Never observed, no mosaic: background 60 blended 60 % towards grey 128.
  const cv::Vec3b unobs = pic.at<cv::Vec3b>(10, 10);
  EXPECT_NEAR(unobs[0], 0.4 * 60 + 0.6 * 128, 1.0);
  EXPECT_EQ(unobs[0], unobs[2]);

  // North-up flips rows; the legend adds a footer at least 440 px wide.
  o.north_up = true;
  o.legend = true;
  const cv::Mat up = ds::render_map_picture(mosaic, map, {label}, o);
  EXPECT_EQ(up.size(), cv::Size(440, 200 + o.footer_px));
  EXPECT_EQ(up.at<cv::Vec3b>(199 - 150, 155), cv::Vec3b(0, 200, 0));
  EXPECT_GT(up.at<cv::Vec3b>(199 - 102, 102)[2], 150);
}

TEST(MapPicture, BadLayersRejected) {
  ds::MapLayers l;
  EXPECT_THROW(ds::render_map_picture(nullptr, l, {}), std::invalid_argument);
  l.grid = two_metres();
  l.observations = cv::Mat::zeros(40, 40, CV_32S);
  l.dirty = cv::Mat::zeros(10, 10, CV_8U);
  EXPECT_THROW(ds::render_map_picture(nullptr, l, {}), std::invalid_argument);
  l.dirty = cv::Mat::zeros(40, 40, CV_8U);
  EXPECT_NO_THROW(ds::render_map_picture(nullptr, l, {}));
}
