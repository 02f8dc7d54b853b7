#include "synth_params_schema.h"

#include <stdexcept>
#include <variant>

namespace dirtflow::plugins {
namespace {

using stages::SynthParams;

// One row per field. The member pointer gives both the type and the default.
struct Field {
  const char* name;
  std::variant<std::uint64_t SynthParams::*, int SynthParams::*, double SynthParams::*,
               bool SynthParams::*, std::string SynthParams::*>
      member;
  const char* unit;
  const char* description;
};

const std::vector<Field>& fields() {
  static const std::vector<Field> table = {
    {"seed", &SynthParams::seed, "", "scene seed; frame k uses (seed, k)"},
    {"width", &SynthParams::width, "px", "image width"},
    {"height", &SynthParams::height, "px", "image height"},
    {"fx", &SynthParams::fx, "px", "focal length x"},
    {"fy", &SynthParams::fy, "px", "focal length y"},
    {"cx", &SynthParams::cx, "px", "principal point x"},
    {"cy", &SynthParams::cy, "px", "principal point y"},
    {"camera_height_m", &SynthParams::camera_height_m, "m", "optical centre above the floor"},
    {"camera_tilt_deg", &SynthParams::camera_tilt_deg, "deg", "optical axis below the horizontal"},
    {"camera_forward_m", &SynthParams::camera_forward_m, "m", "camera ahead of the robot's centre of rotation"},
    {"frame_count", &SynthParams::frame_count, "", "frames in the sequence"},
    {"frame_rate_hz", &SynthParams::frame_rate_hz, "Hz", "nominal frame rate, 10-30 like the database"},
    {"timestamp_jitter", &SynthParams::timestamp_jitter, "", "timestamp jitter, fraction of the period, < 0.4"},
    {"start_time_s", &SynthParams::start_time_s, "s", "timestamp of frame 0"},
    {"speed_mps", &SynthParams::speed_mps, "m/s", "mean linear speed while driving"},
    {"max_drive_distance_m", &SynthParams::max_drive_distance_m, "m", "forward drive is capped at this distance"},
    {"turn_amplitude_deg", &SynthParams::turn_amplitude_deg, "deg", "in-place turn amplitude; weaving is 1/3 of it"},
    {"room_front_m", &SynthParams::room_front_m, "m", "front wall, ahead of the start position"},
    {"room_back_m", &SynthParams::room_back_m, "m", "back wall, behind the start position"},
    {"room_half_width_m", &SynthParams::room_half_width_m, "m", "side walls at +-this"},
    {"walls", &SynthParams::walls, "", "render the room walls (else the floor continues)"},
    {"texture_resolution_m", &SynthParams::texture_resolution_m, "m/texel", "floor texture texel size"},
    {"floor_image_path", &SynthParams::floor_image_path, "", "optional image texture (tiled); empty = procedural"},
    {"floor_image_tile_m", &SynthParams::floor_image_tile_m, "m", "physical width of floor_image_path's image"},
    {"floor_image_flips", &SynthParams::floor_image_flips, "", "mirror each repeat of the image at random, so the floor does not repeat exactly"},
    {"min_items", &SynthParams::min_items, "", "items per dirty scene, at least"},
    {"max_items", &SynthParams::max_items, "", "items per dirty scene, at most"},
    {"min_item_spacing_m", &SynthParams::min_item_spacing_m, "m", "gap between item footprints, at least"},
    {"dirty_area_near_m", &SynthParams::dirty_area_near_m, "m", "dirty area starts this far ahead of the start"},
    {"dirty_area_far_m", &SynthParams::dirty_area_far_m, "m", "dirty area ends this far ahead"},
    {"dirty_area_half_width_m", &SynthParams::dirty_area_half_width_m, "m", "dirty area spans +-this laterally"},
    {"boxes", &SynthParams::boxes, "", "cardboard/plastic boxes standing on the floor"},
    {"chairs", &SynthParams::chairs, "", "chairs: 4 legs + seat each"},
    {"exposure", &SynthParams::exposure, "", "overall brightness gain"},
    {"exposure_jitter", &SynthParams::exposure_jitter, "fraction", "per-frame gain variation, std dev"},
    {"vignetting", &SynthParams::vignetting, "fraction", "brightness loss at the image corner"},
    {"shadow_strength", &SynthParams::shadow_strength, "fraction", "light removed in the core of a clutter shadow"},
    {"specular_strength", &SynthParams::specular_strength, "", "scales the floor's gloss (0 = matte everywhere)"},
    {"colour_noise", &SynthParams::colour_noise, "8-bit units", "read noise std dev before blur"},
    {"shot_noise", &SynthParams::shot_noise, "8-bit units", "shot noise: variance = shot_noise * intensity"},
    {"blur_sigma", &SynthParams::blur_sigma, "", "Gaussian optical blur (px); 0 = off"},
    {"min_range_m", &SynthParams::min_range_m, "m", "no reading closer than this"},
    {"max_range_m", &SynthParams::max_range_m, "m", "no reading beyond this"},
    {"depth_noise_coeff", &SynthParams::depth_noise_coeff, "", "sigma_z = coeff * z^2 (1/m), i.e. in inverse depth"},
    {"depth_quantisation", &SynthParams::depth_quantisation, "", "disparity step: delta_z = q * z^2 (1/m); 0 = off"},
    {"projector_baseline_m", &SynthParams::projector_baseline_m, "", "IR projector offset, gives shadows left of objects (m); 0 = off"},
    {"edge_dropout", &SynthParams::edge_dropout, "", "probability of no reading at a depth edge"},
    {"edge_threshold", &SynthParams::edge_threshold, "", "depth jump that counts as an edge, relative to z"},
    {"random_dropout", &SynthParams::random_dropout, "", "probability of no reading anywhere"},
    {"dark_dropout", &SynthParams::dark_dropout, "", "probability of no reading on very dark floor/dirt"},
    {"specular_dropout", &SynthParams::specular_dropout, "", "probability of no reading on a bright specular spot"},
  };
  return table;
}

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

ParamSchema synth_param_schema() {
  const SynthParams d;
  ParamSchema schema = {
      ParamSpec::enumeration("floor", stages::to_string(d.floor), floor_names()).doc("floor kind"),
      ParamSpec::enumeration("dirt", stages::to_string(d.dirt), dirt_names())
          .doc("dirt group; clean = no items"),
  };
  for (const Field& f : fields()) {
    ParamSpec spec = std::visit(
        [&](auto member) -> ParamSpec {
          using T = std::decay_t<decltype(d.*member)>;
          if constexpr (std::is_same_v<T, std::uint64_t>)
            return ParamSpec::integer(f.name, std::int64_t(d.*member)).range(0, 9.007e15);
          else if constexpr (std::is_same_v<T, int>)
            return ParamSpec::integer(f.name, d.*member);
          else if constexpr (std::is_same_v<T, double>)
            return ParamSpec::real(f.name, d.*member);
          else if constexpr (std::is_same_v<T, bool>)
            return ParamSpec::boolean(f.name, d.*member);
          else
            return ParamSpec::string(f.name, d.*member);
        },
        f.member);
    schema.push_back(spec.unit_of(f.unit).doc(f.description));
  }
  return schema;
}

SynthParams synth_params_from(const Params& params) {
  SynthParams p;
  p.floor = *stages::parse_floor_type(params.get_string("floor"));
  p.dirt = *stages::parse_dirt_group(params.get_string("dirt"));
  for (const Field& f : fields()) {
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(p.*member)>;
          if constexpr (std::is_same_v<T, std::uint64_t>)
            p.*member = std::uint64_t(params.get_int(f.name));
          else if constexpr (std::is_same_v<T, int>)
            p.*member = int(params.get_int(f.name));
          else if constexpr (std::is_same_v<T, double>)
            p.*member = params.get_double(f.name);
          else if constexpr (std::is_same_v<T, bool>)
            p.*member = params.get_bool(f.name);
          else
            p.*member = params.get_string(f.name);
        },
        f.member);
  }
  if (auto err = p.validate(); !err.empty()) throw std::invalid_argument(err);
  return p;
}

}  // namespace dirtflow::plugins
