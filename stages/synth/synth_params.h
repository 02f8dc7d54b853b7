// Parameters of the built-in synthetic scene renderer (stage `synth`).
//
// Every knob of a synthetic scene: camera and mount, robot trajectory, floor, dirt,
// clutter, photometry and the Kinect-like depth sensor model. Defaults reproduce the IPA
// dirt database recordings (Bormann et al., ICRA 2013): a Kinect 1.26 m above the floor,
// tilted 30 deg down, 640x480, fx = fy = 525, driven forward into a dirty area, turning,
// then backing out. See stages/synth/README.md and synthetic_scene.h.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace dirtflow::stages {

/// The five floors of the IPA dirt database.
enum class FloorType {
  kCarpet,    ///< dark mottled carpet with grain and flecks (no gloss)
  kCorridor,  ///< light terrazzo tiles with metal bars at the joints (glossy)
  kKitchen,   ///< ceramic tiles with grout lines, per-tile variation (glossy)
  kLinoleum,  ///< speckled, marbled linoleum sheets with seams (semi-glossy)
  kOffice,    ///< wood laminate planks, staggered (semi-glossy)
};

/// The ten groups of the IPA dirt database ("clean" = no items).
enum class DirtGroup {
  kClean,
  kFood,
  kFuzz,
  kLeaves,
  kOffice,
  kPaper1,  ///< white / bright paper snippets
  kPaper2,  ///< coloured paper snippets (green, brown, black, ...)
  kPaper3,  ///< small torn paper: confetti, strips, paper balls
  kStones,
  kStreetdirt,
};

std::string to_string(FloorType floor);
std::string to_string(DirtGroup group);
/// "carpet", "corridor", ... (case-sensitive, lower case); nullopt if unknown.
std::optional<FloorType> parse_floor_type(std::string_view text);
/// "clean", "food", "fuzz", "leaves", "office", "paper1".."paper3", "stones", "streetdirt".
std::optional<DirtGroup> parse_dirt_group(std::string_view text);

inline constexpr FloorType kAllFloorTypes[] = {FloorType::kCarpet, FloorType::kCorridor,
                                               FloorType::kKitchen, FloorType::kLinoleum,
                                               FloorType::kOffice};
inline constexpr DirtGroup kAllDirtGroups[] = {
    DirtGroup::kClean,  DirtGroup::kFood,      DirtGroup::kFuzz,   DirtGroup::kLeaves,
    DirtGroup::kOffice, DirtGroup::kPaper1,    DirtGroup::kPaper2, DirtGroup::kPaper3,
    DirtGroup::kStones, DirtGroup::kStreetdirt};

struct SynthParams {
  // --- scene identity ---------------------------------------------------------------
  std::uint64_t seed = 1;                ///< scene seed; frame k uses (seed, k) (-)
  FloorType floor = FloorType::kCarpet;  ///< floor kind
  DirtGroup dirt = DirtGroup::kPaper1;   ///< dirt group; kClean = no items

  // --- camera (Kinect v1 defaults) --------------------------------------------------
  int width = 640;    ///< image width (px)
  int height = 480;   ///< image height (px)
  double fx = 525.0;  ///< focal length x (px)
  double fy = 525.0;  ///< focal length y (px)
  double cx = 319.5;  ///< principal point x (px)
  double cy = 239.5;  ///< principal point y (px)

  // --- mount ------------------------------------------------------------------------
  double camera_height_m = 1.26;  ///< optical centre above the floor (m)
  double camera_tilt_deg = 30.0;  ///< optical axis below the horizontal (deg)
  double camera_forward_m = 0.0;  ///< camera ahead of the robot's centre of rotation (m)

  // --- trajectory: forward (weaving), turn in place left/right, backward -----------
  int frame_count = 150;              ///< frames in the sequence (-)
  double frame_rate_hz = 15.0;        ///< nominal frame rate, 10-30 like the database (Hz)
  double timestamp_jitter = 0.1;      ///< timestamp jitter, fraction of the period, < 0.4 (-)
  double start_time_s = 0.0;          ///< timestamp of frame 0 (s)
  double speed_mps = 0.25;            ///< mean linear speed while driving (m/s)
  double max_drive_distance_m = 1.2;  ///< forward drive is capped at this distance (m)
  double turn_amplitude_deg = 25.0;   ///< in-place turn amplitude; weaving is 1/3 of it (deg)

  // --- room and floor texture -------------------------------------------------------
  double room_front_m = 4.6;            ///< front wall, ahead of the start position (m)
  double room_back_m = 1.0;             ///< back wall, behind the start position (m)
  double room_half_width_m = 2.4;       ///< side walls at +-this (m)
  bool walls = true;                    ///< render the room walls (else the floor continues)
  double texture_resolution_m = 0.002;  ///< floor texture texel size (m/texel)
  std::string floor_image_path;         ///< optional image texture (tiled); empty = procedural
  double floor_image_tile_m = 0.5;      ///< physical width of floor_image_path's image (m)
  /// Mirror each repeat of the image at random (in x, y, both or not), seeded by the scene seed:
  /// the floor then no longer repeats exactly at the image's width, as a real floor does not.
  bool floor_image_flips = false;

  // --- dirt ----------------------------------------------------------------------------
  int min_items = 6;                     ///< items per dirty scene, at least (-)
  int max_items = 10;                    ///< items per dirty scene, at most (-)
  double min_item_spacing_m = 0.20;      ///< gap between item footprints, at least (m)
  double dirty_area_near_m = 1.2;        ///< dirty area starts this far ahead of the start (m)
  double dirty_area_far_m = 2.8;         ///< dirty area ends this far ahead (m)
  double dirty_area_half_width_m = 0.7;  ///< dirty area spans +-this laterally (m)

  // --- clutter --------------------------------------------------------------------------
  int boxes = 2;   ///< cardboard/plastic boxes standing on the floor (-)
  int chairs = 1;  ///< chairs: 4 legs + seat each (-)

  // --- photometry -----------------------------------------------------------------------
  double exposure = 1.0;           ///< overall brightness gain (-)
  double exposure_jitter = 0.04;   ///< per-frame gain variation, std dev (fraction)
  double vignetting = 0.25;        ///< brightness loss at the image corner (fraction)
  double shadow_strength = 0.55;   ///< light removed in the core of a clutter shadow (fraction)
  double specular_strength = 1.0;  ///< scales the floor's gloss (0 = matte everywhere) (-)
  double colour_noise = 2.5;       ///< read noise std dev before blur (8-bit units)
  double shot_noise = 0.08;        ///< shot noise: variance = shot_noise * intensity (8-bit units)
  double blur_sigma = 0.7;         ///< Gaussian optical blur (px); 0 = off

  // --- depth sensor (Kinect v1; Khoshelham & Elberink 2012) ------------------------------
  double min_range_m = 0.5;             ///< no reading closer than this (m)
  double max_range_m = 4.5;             ///< no reading beyond this (m)
  double depth_noise_coeff = 1.5e-3;    ///< sigma_z = coeff * z^2 (1/m), i.e. in inverse depth
  double depth_quantisation = 2.85e-3;  ///< disparity step: delta_z = q * z^2 (1/m); 0 = off
  double projector_baseline_m =
      0.075;                  ///< IR projector offset, gives shadows left of objects (m); 0 = off
  double edge_dropout = 0.7;  ///< probability of no reading at a depth edge (-)
  double edge_threshold = 0.03;   ///< depth jump that counts as an edge, relative to z (-)
  double random_dropout = 0.003;  ///< probability of no reading anywhere (-)
  double dark_dropout = 0.5;      ///< probability of no reading on very dark floor/dirt (-)
  double specular_dropout = 0.6;  ///< probability of no reading on a bright specular spot (-)

  /// Empty when every field is in range; otherwise one sentence naming the first bad field.
  std::string validate() const;
  /// "<floor>-<dirt>", the database's scene naming.
  std::string scene_name() const { return to_string(floor) + "-" + to_string(dirt); }
};

}  // namespace dirtflow::stages
