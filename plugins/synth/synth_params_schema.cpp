#include "synth_params_schema.h"

#include <stdexcept>

namespace dirtflow::plugins {
namespace {

using stages::SynthParams;

std::vector<std::string> floor_names() {
  std::vector<std::string> out;
  for (auto f : stages::kAllFloorTypes) out.push_back(stages::to_string(f));
  return out;
}
std::vector<std::string> dirt_names() {
  std::vector<std::string> out;
  for (auto d : stages::kAllDirtGroups) out.push_back(stages::to_string(d));
  return out;
}

}  // namespace

const ParamTable<SynthParams>& synth_param_table() {
  static const auto table = [] {
    using S = SynthParams;
    ParamTable<S> t;
    t.enumeration("floor", &S::floor, floor_names(), stages::parse_floor_type).doc("floor kind");
    t.enumeration("dirt", &S::dirt, dirt_names(), stages::parse_dirt_group)
        .doc("dirt group; clean = no items");
    t.integer("seed", &S::seed).range(0, 9.007e15).doc("scene seed; frame k uses (seed, k)");
    t.integer("width", &S::width).unit_of("px").doc("image width");
    t.integer("height", &S::height).unit_of("px").doc("image height");
    t.real("fx", &S::fx).unit_of("px").doc("focal length x");
    t.real("fy", &S::fy).unit_of("px").doc("focal length y");
    t.real("cx", &S::cx).unit_of("px").doc("principal point x");
    t.real("cy", &S::cy).unit_of("px").doc("principal point y");
    t.real("camera_height_m", &S::camera_height_m)
        .unit_of("m")
        .doc("optical centre above the floor");
    t.real("camera_tilt_deg", &S::camera_tilt_deg)
        .unit_of("deg")
        .doc("optical axis below the horizontal");
    t.real("camera_forward_m", &S::camera_forward_m)
        .unit_of("m")
        .doc("camera ahead of the robot's centre of rotation");
    t.integer("frame_count", &S::frame_count).doc("frames in the sequence");
    t.real("frame_rate_hz", &S::frame_rate_hz)
        .unit_of("Hz")
        .doc("nominal frame rate, 10-30 like the database");
    t.real("timestamp_jitter", &S::timestamp_jitter)
        .doc("timestamp jitter, fraction of the period, < 0.4");
    t.real("start_time_s", &S::start_time_s).unit_of("s").doc("timestamp of frame 0");
    t.real("speed_mps", &S::speed_mps).unit_of("m/s").doc("mean linear speed while driving");
    t.real("max_drive_distance_m", &S::max_drive_distance_m)
        .unit_of("m")
        .doc("forward drive is capped at this distance");
    t.real("turn_amplitude_deg", &S::turn_amplitude_deg)
        .unit_of("deg")
        .doc("in-place turn amplitude; weaving is 1/3 of it");
    t.real("room_front_m", &S::room_front_m)
        .unit_of("m")
        .doc("front wall, ahead of the start position");
    t.real("room_back_m", &S::room_back_m).unit_of("m").doc("back wall, behind the start position");
    t.real("room_half_width_m", &S::room_half_width_m).unit_of("m").doc("side walls at +-this");
    t.boolean("walls", &S::walls).doc("render the room walls (else the floor continues)");
    t.real("texture_resolution_m", &S::texture_resolution_m)
        .unit_of("m/texel")
        .doc("floor texture texel size");
    t.string("floor_image_path", &S::floor_image_path)
        .doc("optional image texture (tiled); empty = procedural");
    t.real("floor_image_tile_m", &S::floor_image_tile_m)
        .unit_of("m")
        .doc("physical width of floor_image_path's image");
    t.boolean("floor_image_flips", &S::floor_image_flips)
        .doc("mirror each repeat of the image at random, so the floor does not repeat exactly");
    t.integer("min_items", &S::min_items).doc("items per dirty scene, at least");
    t.integer("max_items", &S::max_items).doc("items per dirty scene, at most");
    t.real("min_item_spacing_m", &S::min_item_spacing_m)
        .unit_of("m")
        .doc("gap between item footprints, at least");
    t.real("dirty_area_near_m", &S::dirty_area_near_m)
        .unit_of("m")
        .doc("dirty area starts this far ahead of the start");
    t.real("dirty_area_far_m", &S::dirty_area_far_m)
        .unit_of("m")
        .doc("dirty area ends this far ahead");
    t.real("dirty_area_half_width_m", &S::dirty_area_half_width_m)
        .unit_of("m")
        .doc("dirty area spans +-this laterally");
    t.integer("boxes", &S::boxes).doc("cardboard/plastic boxes standing on the floor");
    t.integer("chairs", &S::chairs).doc("chairs: 4 legs + seat each");
    t.real("exposure", &S::exposure).doc("overall brightness gain");
    t.real("exposure_jitter", &S::exposure_jitter)
        .unit_of("fraction")
        .doc("per-frame gain variation, std dev");
    t.real("vignetting", &S::vignetting)
        .unit_of("fraction")
        .doc("brightness loss at the image corner");
    t.real("shadow_strength", &S::shadow_strength)
        .unit_of("fraction")
        .doc("light removed in the core of a clutter shadow");
    t.real("specular_strength", &S::specular_strength)
        .doc("scales the floor's gloss (0 = matte everywhere)");
    t.real("colour_noise", &S::colour_noise)
        .unit_of("8-bit units")
        .doc("read noise std dev before blur");
    t.real("shot_noise", &S::shot_noise)
        .unit_of("8-bit units")
        .doc("shot noise: variance = shot_noise * intensity");
    t.real("blur_sigma", &S::blur_sigma).doc("Gaussian optical blur (px); 0 = off");
    t.real("min_range_m", &S::min_range_m).unit_of("m").doc("no reading closer than this");
    t.real("max_range_m", &S::max_range_m).unit_of("m").doc("no reading beyond this");
    t.real("depth_noise_coeff", &S::depth_noise_coeff)
        .doc("sigma_z = coeff * z^2 (1/m), i.e. in inverse depth");
    t.real("depth_quantisation", &S::depth_quantisation)
        .doc("disparity step: delta_z = q * z^2 (1/m); 0 = off");
    t.real("projector_baseline_m", &S::projector_baseline_m)
        .doc("IR projector offset, gives shadows left of objects (m); 0 = off");
    t.real("edge_dropout", &S::edge_dropout).doc("probability of no reading at a depth edge");
    t.real("edge_threshold", &S::edge_threshold)
        .doc("depth jump that counts as an edge, relative to z");
    t.real("random_dropout", &S::random_dropout).doc("probability of no reading anywhere");
    t.real("dark_dropout", &S::dark_dropout)
        .doc("probability of no reading on very dark floor/dirt");
    t.real("specular_dropout", &S::specular_dropout)
        .doc("probability of no reading on a bright specular spot");
    return t;
  }();
  return table;
}

ParamSchema synth_param_schema() { return synth_param_table().schema(); }

SynthParams synth_params_from(const Params& params) {
  SynthParams p = synth_param_table().read(params);
  if (auto err = p.validate(); !err.empty()) throw std::invalid_argument(err);
  return p;
}

}  // namespace dirtflow::plugins
