// Procedural floor albedos of the five database floors, and tiled image textures.
//
// Everything is built from a few OpenCV primitives (random fields resized with bicubic
// interpolation for smooth noise, per-texel random fields for grain), plus per-texel loops for
// the tile / plank layout. Values are albedo (BGR, [0, 1]); the illumination is applied later.
#include "synth/synth_internal.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace dirtflow::stages::synth_detail {
namespace {

// Smooth zero-mean noise of roughly unit std dev with features of `fx` x `fy` texels.
cv::Mat smooth_noise(cv::Size size, double fx, double fy, cv::RNG& rng) {
  const cv::Size small(std::max(2, static_cast<int>(std::ceil(size.width / fx)) + 3),
                       std::max(2, static_cast<int>(std::ceil(size.height / fy)) + 3));
  cv::Mat coarse(small, CV_32F);
  rng.fill(coarse, cv::RNG::NORMAL, 0.0, 1.0);
  cv::Mat out;
  cv::resize(coarse, out, size, 0, 0, cv::INTER_CUBIC);
  return out;
}

// Per-texel white noise N(0, sigma).
cv::Mat white_noise(cv::Size size, double sigma, cv::RNG& rng) {
  cv::Mat n(size, CV_32F);
  rng.fill(n, cv::RNG::NORMAL, 0.0, sigma);
  return n;
}

// albedo(c) = base(c) * (1 + m) for a single-channel modulation m (in place).
void modulate(cv::Mat& albedo, const cv::Mat& m) {
  for (int r = 0; r < albedo.rows; ++r) {
    auto* a = albedo.ptr<cv::Vec3f>(r);
    const float* mm = m.ptr<float>(r);
    for (int c = 0; c < albedo.cols; ++c) a[c] *= (1.0f + mm[c]);
  }
}

cv::Mat carpet(cv::Size size, double res, cv::RNG& rng) {
  // Dark blue-grey loop-pile office carpet: mottled dye, tufts in rows, light and dark flecks.
  cv::Mat albedo(size, CV_32FC3, cv::Scalar(0.30, 0.265, 0.245));
  cv::Mat m = smooth_noise(size, 0.06 / res, 0.06 / res, rng) * 0.07f;
  m += smooth_noise(size, 0.012 / res, 0.012 / res, rng) * 0.06f;
  cv::Mat grain = white_noise(size, 0.22, rng);
  cv::GaussianBlur(grain, grain, cv::Size(3, 3), 0.6);
  m += grain;
  // tuft rows every 3.5 mm along world y
  for (int r = 0; r < size.height; ++r) {
    const float s = 0.05f * static_cast<float>(std::sin(2.0 * CV_PI * (r + 0.5) * res / 0.0035));
    float* mm = m.ptr<float>(r);
    for (int c = 0; c < size.width; ++c) mm[c] += s;
  }
  modulate(albedo, m);
  // flecks: 3 % lighter grey-blue fibres, 2 % near-black
  cv::Mat u(size, CV_32F);
  rng.fill(u, cv::RNG::UNIFORM, 0.0, 1.0);
  for (int r = 0; r < size.height; ++r) {
    auto* a = albedo.ptr<cv::Vec3f>(r);
    const float* uu = u.ptr<float>(r);
    for (int c = 0; c < size.width; ++c) {
      if (uu[c] < 0.03f)
        a[c] = cv::Vec3f(0.50f, 0.46f, 0.42f) * (0.8f + 10.0f * uu[c]);
      else if (uu[c] > 0.98f)
        a[c] *= 0.35f;
    }
  }
  return albedo;
}

// Per-tile hash -> [0, 1).
float tile_hash(int i, int j, std::uint64_t salt) {
  std::uint64_t h =
      static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^
      (static_cast<std::uint64_t>(j) + 0x632BE59BD9B4E019ull) * 0xBF58476D1CE4E5B9ull ^ salt;
  h ^= h >> 31;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 29;
  return static_cast<float>((h >> 40) * 0x1.0p-24);
}

cv::Mat corridor(cv::Size size, double res, cv::RNG& rng) {
  // Light grey terrazzo, 60 cm tiles, 2 mm joints, aluminium bars every 1.2 m along x.
  cv::Mat albedo(size, CV_32FC3, cv::Scalar(0.60, 0.61, 0.60));
  cv::Mat m = smooth_noise(size, 0.15 / res, 0.15 / res, rng) * 0.05f;
  m += white_noise(size, 0.05, rng);
  modulate(albedo, m);
  // stone chips: thresholded fine noise, three chip colours
  cv::Mat chips = smooth_noise(size, 0.004 / res, 0.004 / res, rng);
  cv::Mat chip_kind(size, CV_32F);
  rng.fill(chip_kind, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(chip_kind, chip_kind, cv::Size(0, 0), 0.006 / res);
  const std::uint64_t salt = rng.next();
  const double tile = 0.6, joint = 0.002, bar = 0.006;
  for (int r = 0; r < size.height; ++r) {
    auto* a = albedo.ptr<cv::Vec3f>(r);
    const float* ch = chips.ptr<float>(r);
    const float* kind = chip_kind.ptr<float>(r);
    const double y = (r + 0.5) * res;
    const int ty = static_cast<int>(std::floor(y / tile));
    const double fy = y - ty * tile;
    for (int c = 0; c < size.width; ++c) {
      const double x = (c + 0.5) * res;
      const int tx = static_cast<int>(std::floor(x / tile));
      const double fx = x - tx * tile;
      if (ch[c] > 1.3f) {
        const float k = kind[c] * 8.0f - std::floor(kind[c] * 8.0f);
        a[c] = k < 0.4f
                   ? cv::Vec3f(0.30f, 0.32f, 0.34f)
                   : (k < 0.75f ? cv::Vec3f(0.82f, 0.84f, 0.85f) : cv::Vec3f(0.42f, 0.50f, 0.58f));
      }
      a[c] *= 0.96f + 0.08f * tile_hash(tx, ty, salt);
      const double bx = std::fmod(x + 0.0, 2.0 * tile);
      if (bx < bar)
        a[c] = cv::Vec3f(0.78f, 0.78f, 0.80f) * (0.9f + 0.2f * tile_hash(c, r, salt));
      else if (fx < joint || fy < joint)
        a[c] *= 0.55f;
    }
  }
  return albedo;
}

cv::Mat kitchen(cv::Size size, double res, cv::RNG& rng) {
  // Off-white ceramic tiles 30 cm, 4 mm grey grout, per-tile brightness and hue variation.
  cv::Mat albedo(size, CV_32FC3, cv::Scalar(0.76, 0.79, 0.81));
  cv::Mat m = smooth_noise(size, 0.05 / res, 0.05 / res, rng) * 0.025f;
  m += white_noise(size, 0.025, rng);
  modulate(albedo, m);
  cv::Mat grout_noise = white_noise(size, 0.12, rng);
  const std::uint64_t salt = rng.next();
  const double tile = 0.30, grout = 0.004;
  for (int r = 0; r < size.height; ++r) {
    auto* a = albedo.ptr<cv::Vec3f>(r);
    const float* gn = grout_noise.ptr<float>(r);
    const double y = (r + 0.5) * res;
    const int ty = static_cast<int>(std::floor(y / tile));
    const double fy = y - ty * tile;
    for (int c = 0; c < size.width; ++c) {
      const double x = (c + 0.5) * res;
      const int tx = static_cast<int>(std::floor(x / tile));
      const double fx = x - tx * tile;
      if (fx < grout || fy < grout) {
        a[c] = cv::Vec3f(0.42f, 0.45f, 0.47f) * (1.0f + gn[c]);
      } else {
        const float v = tile_hash(tx, ty, salt), hue = tile_hash(ty, tx, salt + 1);
        a[c] = cv::Vec3f(a[c][0] * (0.95f + 0.06f * v - 0.02f * hue), a[c][1] * (0.95f + 0.06f * v),
                         a[c][2] * (0.95f + 0.06f * v + 0.02f * hue));
        // bevelled tile edge: slightly darker within 2 mm of the grout
        const double e = std::min({fx - grout, fy - grout, tile - fx, tile - fy});
        if (e < 0.002) a[c] *= 0.9f;
      }
    }
  }
  return albedo;
}

cv::Mat linoleum(cv::Size size, double res, cv::RNG& rng) {
  // Sage-beige speckled, marbled sheet linoleum, 2 m sheets with a welded seam.
  cv::Mat albedo(size, CV_32FC3, cv::Scalar(0.50, 0.57, 0.60));
  cv::Mat marble = smooth_noise(size, 0.25 / res, 0.03 / res, rng) * 0.06f;
  marble += smooth_noise(size, 0.06 / res, 0.008 / res, rng) * 0.05f;
  marble += white_noise(size, 0.03, rng);
  modulate(albedo, marble);
  cv::Mat speck = smooth_noise(size, 0.0025 / res, 0.0025 / res, rng);
  cv::Mat kind(size, CV_32F);
  rng.fill(kind, cv::RNG::UNIFORM, 0.0, 1.0);
  for (int r = 0; r < size.height; ++r) {
    auto* a = albedo.ptr<cv::Vec3f>(r);
    const float* s = speck.ptr<float>(r);
    const float* k = kind.ptr<float>(r);
    const double y = (r + 0.5) * res;
    const bool seam = std::fmod(y, 2.0) < 0.003;
    for (int c = 0; c < size.width; ++c) {
      if (std::abs(s[c]) > 1.5f)
        a[c] = s[c] > 0 ? cv::Vec3f(0.74f, 0.78f, 0.80f) * (0.95f + 0.1f * k[c])
                        : cv::Vec3f(0.28f, 0.33f, 0.34f) * (0.9f + 0.2f * k[c]);
      if (seam) a[c] *= 0.7f;
    }
  }
  return albedo;
}

cv::Mat office(cv::Size size, double res, cv::RNG& rng) {
  // Oak-coloured laminate planks 1.2 m x 0.2 m, staggered rows, grain along the plank (world x).
  cv::Mat albedo(size, CV_32FC3, cv::Scalar(0.34, 0.50, 0.66));
  cv::Mat grain = smooth_noise(size, 0.25 / res, 0.0025 / res, rng) * 0.10f;
  grain += smooth_noise(size, 0.06 / res, 0.0008 / res + 1.0, rng) * 0.05f;
  grain += white_noise(size, 0.03, rng);
  cv::Mat knots = smooth_noise(size, 0.03 / res, 0.015 / res, rng);
  const std::uint64_t salt = rng.next();
  const double plank_l = 1.2, plank_w = 0.2, gap = 0.0015;
  for (int r = 0; r < size.height; ++r) {
    auto* a = albedo.ptr<cv::Vec3f>(r);
    const float* g = grain.ptr<float>(r);
    const float* kn = knots.ptr<float>(r);
    const double y = (r + 0.5) * res;
    const int row = static_cast<int>(std::floor(y / plank_w));
    const double fy = y - row * plank_w;
    const double shift = plank_l * tile_hash(row, 7, salt);
    for (int c = 0; c < size.width; ++c) {
      const double x = (c + 0.5) * res + shift;
      const int col = static_cast<int>(std::floor(x / plank_l));
      const double fx = x - col * plank_l;
      const float v = tile_hash(col, row, salt), h = tile_hash(row, col, salt + 3);
      float f = 1.0f + g[c] + 0.14f * (v - 0.5f);
      if (kn[c] > 2.6f) f *= 0.75f;  // occasional darker knots
      a[c] = cv::Vec3f(a[c][0] * f * (1.0f - 0.08f * h), a[c][1] * f,
                       a[c][2] * f * (1.0f + 0.05f * h));
      if (fx < gap || fy < gap) a[c] *= 0.45f;
    }
  }
  return albedo;
}

}  // namespace

FloorMaterial floor_material(FloorType floor) {
  switch (floor) {
    case FloorType::kCarpet:
      return {0.0, 16.0};
    case FloorType::kCorridor:
      return {0.35, 64.0};
    case FloorType::kKitchen:
      return {0.45, 128.0};
    case FloorType::kLinoleum:
      return {0.25, 32.0};
    case FloorType::kOffice:
      return {0.20, 32.0};
  }
  return {};
}

cv::Mat make_floor_albedo(FloorType floor, cv::Size size, double res, std::mt19937_64& rng) {
  cv::RNG cvrng(rng());
  cv::Mat a;
  switch (floor) {
    case FloorType::kCarpet:
      a = carpet(size, res, cvrng);
      break;
    case FloorType::kCorridor:
      a = corridor(size, res, cvrng);
      break;
    case FloorType::kKitchen:
      a = kitchen(size, res, cvrng);
      break;
    case FloorType::kLinoleum:
      a = linoleum(size, res, cvrng);
      break;
    case FloorType::kOffice:
      a = office(size, res, cvrng);
      break;
  }
  cv::max(a, 0.0, a);
  cv::min(a, 1.0, a);
  return a;
}

cv::Mat load_image_albedo(const std::string& path, double tile_m, cv::Size size, double res,
                          std::optional<std::uint64_t> flip_seed) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty())
    throw std::invalid_argument("synth: cannot read floor image '" + path +
                                "' (missing file or unsupported format)");
  const int tw = std::max(1, static_cast<int>(std::lround(tile_m / res)));
  const int th = std::max(1, static_cast<int>(std::lround(tile_m / res * img.rows / img.cols)));
  cv::Mat tile;
  cv::resize(img, tile, cv::Size(tw, th), 0, 0, tw < img.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::Mat big;
  cv::repeat(tile, size.height / th + 1, size.width / tw + 1, big);
  if (flip_seed) {
    // Its own generator: the rest of the scene (items, path, noise) stays what it was.
    std::mt19937_64 flips(*flip_seed ^ 0x9e3779b97f4a7c15ULL);
    cv::Mat mirrored;
    for (int y = 0; y < big.rows; y += th)
      for (int x = 0; x < big.cols; x += tw) {
        const int choice = int(flips() % 4);  // 0 as is, 1 about x, 2 about y, 3 both
        if (choice == 0) continue;
        cv::flip(tile, mirrored, choice == 1 ? 0 : choice == 2 ? 1 : -1);
        mirrored.copyTo(big(cv::Rect(x, y, tw, th)));
      }
  }
  cv::Mat out;
  big(cv::Rect(0, 0, size.width, size.height)).convertTo(out, CV_32FC3, 1.0 / 255.0);
  return out;
}

}  // namespace dirtflow::stages::synth_detail
