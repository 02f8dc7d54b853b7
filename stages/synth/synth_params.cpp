#include "synth/synth_params.h"

#include <cmath>
#include <sstream>

namespace dirtflow::stages {
namespace {

constexpr std::string_view kFloorNames[] = {"carpet", "corridor", "kitchen", "linoleum", "office"};
constexpr std::string_view kGroupNames[] = {"clean",  "food",   "fuzz",   "leaves", "office",
                                            "paper1", "paper2", "paper3", "stones", "streetdirt"};

// Builds "<name> = <value> is out of range: <rule>".
template <typename T>
std::string bad(const char* name, T value, const char* rule) {
  std::ostringstream s;
  s << "synth: " << name << " = " << value << " is out of range: " << rule;
  return s.str();
}

}  // namespace

std::string to_string(FloorType floor) { return std::string(kFloorNames[static_cast<int>(floor)]); }
std::string to_string(DirtGroup group) { return std::string(kGroupNames[static_cast<int>(group)]); }

std::optional<FloorType> parse_floor_type(std::string_view text) {
  for (int i = 0; i < 5; ++i)
    if (kFloorNames[i] == text) return static_cast<FloorType>(i);
  return std::nullopt;
}

std::optional<DirtGroup> parse_dirt_group(std::string_view text) {
  for (int i = 0; i < 10; ++i)
    if (kGroupNames[i] == text) return static_cast<DirtGroup>(i);
  return std::nullopt;
}

std::string SynthParams::validate() const {
  auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto finite_in = [](double v, double lo, double hi) {
    return std::isfinite(v) && v >= lo && v <= hi;
  };
  if (width < 16 || width > 8192) return bad("width", width, "16 .. 8192 px");
  if (height < 16 || height > 8192) return bad("height", height, "16 .. 8192 px");
  if (!finite_positive(fx)) return bad("fx", fx, "must be > 0");
  if (!finite_positive(fy)) return bad("fy", fy, "must be > 0");
  if (!std::isfinite(cx)) return bad("cx", cx, "must be finite");
  if (!std::isfinite(cy)) return bad("cy", cy, "must be finite");
  if (!finite_in(camera_height_m, 0.2, 3.0))
    return bad("camera_height_m", camera_height_m, "0.2 .. 3.0 m");
  if (!finite_in(camera_tilt_deg, 5.0, 85.0))
    return bad("camera_tilt_deg", camera_tilt_deg, "5 .. 85 deg");
  if (!finite_in(camera_forward_m, -1.0, 1.0))
    return bad("camera_forward_m", camera_forward_m, "-1 .. 1 m");
  if (frame_count < 1 || frame_count > 1000000) return bad("frame_count", frame_count, "1 .. 1e6");
  if (!finite_in(frame_rate_hz, 0.1, 1000.0))
    return bad("frame_rate_hz", frame_rate_hz, "0.1 .. 1000 Hz");
  if (!finite_in(timestamp_jitter, 0.0, 0.4))
    return bad("timestamp_jitter", timestamp_jitter, "0 .. 0.4");
  if (!std::isfinite(start_time_s) || start_time_s < 0)
    return bad("start_time_s", start_time_s, ">= 0 s");
  if (!finite_in(speed_mps, 0.0, 3.0)) return bad("speed_mps", speed_mps, "0 .. 3 m/s");
  if (!finite_in(max_drive_distance_m, 0.0, 10.0))
    return bad("max_drive_distance_m", max_drive_distance_m, "0 .. 10 m");
  if (!finite_in(turn_amplitude_deg, 0.0, 90.0))
    return bad("turn_amplitude_deg", turn_amplitude_deg, "0 .. 90 deg");
  if (!finite_in(room_front_m, 1.0, 20.0)) return bad("room_front_m", room_front_m, "1 .. 20 m");
  if (!finite_in(room_back_m, 0.2, 20.0)) return bad("room_back_m", room_back_m, "0.2 .. 20 m");
  if (!finite_in(room_half_width_m, 0.5, 20.0))
    return bad("room_half_width_m", room_half_width_m, "0.5 .. 20 m");
  if (!finite_in(texture_resolution_m, 0.0005, 0.05))
    return bad("texture_resolution_m", texture_resolution_m, "0.0005 .. 0.05 m/texel");
  {
    const double texels = (room_front_m + room_back_m) * 2.0 * room_half_width_m /
                          (texture_resolution_m * texture_resolution_m);
    if (texels > 1.2e8)
      return bad("texture_resolution_m", texture_resolution_m,
                 "the room's floor texture would exceed 1.2e8 texels; use a coarser texel or a "
                 "smaller room");
  }
  if (!floor_image_path.empty() && !finite_in(floor_image_tile_m, 0.01, 20.0))
    return bad("floor_image_tile_m", floor_image_tile_m, "0.01 .. 20 m");
  if (min_items < 0 || min_items > 50) return bad("min_items", min_items, "0 .. 50");
  if (max_items < min_items || max_items > 50)
    return bad("max_items", max_items, "min_items .. 50");
  if (!finite_in(min_item_spacing_m, 0.0, 2.0))
    return bad("min_item_spacing_m", min_item_spacing_m, "0 .. 2 m");
  if (!finite_in(dirty_area_near_m, 0.0, 20.0))
    return bad("dirty_area_near_m", dirty_area_near_m, "0 .. 20 m");
  if (!finite_in(dirty_area_far_m, dirty_area_near_m + 0.1, room_front_m - 0.05))
    return bad("dirty_area_far_m", dirty_area_far_m,
               "dirty_area_near_m + 0.1 .. room_front_m - 0.05 m");
  if (!finite_in(dirty_area_half_width_m, 0.05, room_half_width_m - 0.05))
    return bad("dirty_area_half_width_m", dirty_area_half_width_m,
               "0.05 .. room_half_width_m - 0.05 m");
  if (boxes < 0 || boxes > 20) return bad("boxes", boxes, "0 .. 20");
  if (chairs < 0 || chairs > 10) return bad("chairs", chairs, "0 .. 10");
  if (!finite_in(exposure, 0.05, 10.0)) return bad("exposure", exposure, "0.05 .. 10");
  if (!finite_in(exposure_jitter, 0.0, 0.5))
    return bad("exposure_jitter", exposure_jitter, "0 .. 0.5");
  if (!finite_in(vignetting, 0.0, 0.9)) return bad("vignetting", vignetting, "0 .. 0.9");
  if (!finite_in(shadow_strength, 0.0, 1.0))
    return bad("shadow_strength", shadow_strength, "0 .. 1");
  if (!finite_in(specular_strength, 0.0, 5.0))
    return bad("specular_strength", specular_strength, "0 .. 5");
  if (!finite_in(colour_noise, 0.0, 50.0)) return bad("colour_noise", colour_noise, "0 .. 50");
  if (!finite_in(shot_noise, 0.0, 5.0)) return bad("shot_noise", shot_noise, "0 .. 5");
  if (!finite_in(blur_sigma, 0.0, 5.0)) return bad("blur_sigma", blur_sigma, "0 .. 5 px");
  if (!finite_in(min_range_m, 0.0, 5.0)) return bad("min_range_m", min_range_m, "0 .. 5 m");
  if (!finite_in(max_range_m, min_range_m + 0.1, 13.0))
    return bad("max_range_m", max_range_m,
               "min_range_m + 0.1 .. 13 m (16-bit depth at scale 5000)");
  if (!finite_in(depth_noise_coeff, 0.0, 0.1))
    return bad("depth_noise_coeff", depth_noise_coeff, "0 .. 0.1 1/m");
  if (!finite_in(depth_quantisation, 0.0, 0.1))
    return bad("depth_quantisation", depth_quantisation, "0 .. 0.1 1/m");
  if (!finite_in(projector_baseline_m, 0.0, 0.5))
    return bad("projector_baseline_m", projector_baseline_m, "0 .. 0.5 m");
  if (!finite_in(edge_dropout, 0.0, 1.0)) return bad("edge_dropout", edge_dropout, "0 .. 1");
  if (!finite_in(edge_threshold, 0.001, 1.0))
    return bad("edge_threshold", edge_threshold, "0.001 .. 1");
  if (!finite_in(random_dropout, 0.0, 1.0)) return bad("random_dropout", random_dropout, "0 .. 1");
  if (!finite_in(dark_dropout, 0.0, 1.0)) return bad("dark_dropout", dark_dropout, "0 .. 1");
  if (!finite_in(specular_dropout, 0.0, 1.0))
    return bad("specular_dropout", specular_dropout, "0 .. 1");
  return {};
}

}  // namespace dirtflow::stages
