// `dirtflow synth`: writes a synthetic scene as a sequence folder (TUM layout +
// camera.yaml, labels.xml, scene.yaml), several scenes at once, or a contact
// sheet of sample frames per floor type.
//
//   dirtflow synth --out DIR [--floor kitchen] [--dirt paper2] [--seed 3] [--frames 100]
//                  [--set camera_tilt_deg=35]... [--all]
//   dirtflow synth --preview sheet.png
#include <dirtflow/graph.h>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include <iostream>

#include "common/plugin_support.h"
#include "io/atomic_file.h"
#include "io/config_files.h"
#include "io/labels.h"
#include "io/sequence_folder.h"
#include "synth/contact_sheet.h"
#include "synth/synthetic_scene.h"
#include "synth_params_schema.h"

namespace dirtflow::plugins {
namespace {

namespace fs = std::filesystem;

void write_scene_folder(const stages::SynthParams& params, const fs::path& folder) {
  const stages::SyntheticScene scene(params);
  stages::CameraConfig camera;
  camera.intrinsics = scene.intrinsics();
  camera.depth_scale = scene.depth_scale();
  stages::SequenceFolderWriter writer(folder, camera);
  stages::SyntheticFrame frame;
  stages::SynthWorkspace workspace;
  for (int i = 0; i < scene.frame_count(); ++i) {
    scene.render(i, frame, workspace);
    writer.write_frame(frame.timestamp, frame.cloud.colour, frame.depth, frame.world_from_camera);
  }
  writer.write_labels(scene.labels());
  stages::SceneInfo info;
  info.name = scene.scene_name();
  info.floor = scene.floor_name();
  info.dirt = scene.dirt_group();
  info.grid = scene.grid();
  writer.write_scene(info);
  writer.close();
}

int run_synth(CommandContext& ctx) {
  CLI::App app{"Writes synthetic dirty-floor scenes as sequence folders, or a contact sheet."};
  app.name(ctx.program + " synth");
  std::string out, preview, floor, dirt;
  long long seed = -1, frames = -1;
  std::vector<std::string> sets;
  bool all = false;
  app.add_option("--out,-o", out, "output folder (one scene), or parent folder (--all)");
  app.add_option("--floor", floor, "carpet, corridor, kitchen, linoleum, office");
  app.add_option("--dirt", dirt,
                 "clean, food, fuzz, leaves, office, paper1, paper2, paper3, stones, streetdirt");
  app.add_option("--seed", seed, "scene seed");
  app.add_option("--frames", frames, "frames per scene")->check(CLI::PositiveNumber);
  app.add_option("--set", sets,
                 "any scene parameter: name=value (see `dirtflow describe synthetic_scene`)");
  app.add_flag("--all", all,
               "every floor x dirt group, as <out>/<floor>-<dirt>/, plus dirt_database.txt");
  app.add_option("--preview", preview, "write a contact sheet PNG (sample frames per floor type)");
  std::vector<std::string> args(ctx.args.rbegin(), ctx.args.rend());  // CLI11 takes them reversed
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (out.empty() && preview.empty()) {
    std::cerr << app.help();
    return 2;
  }

  // Parameters: defaults, then the shortcuts, then --set; each checked by the schema.
  const ParamSchema schema = synth_param_schema();
  Params params = Params::defaults(schema);
  auto set_param = [&](const std::string& name, const std::string& text) {
    if (const ParamSpec* spec = find_param(schema, name))
      return params.set(name, parse_param_value(*spec, text));
    const std::vector<std::string> names = [&] {
      std::vector<std::string> n;
      for (const auto& s : schema) n.push_back(s.name);
      return n;
    }();
    const std::string guess = did_you_mean(name, names);
    throw std::invalid_argument("unknown scene parameter '" + name + "'" +
                                (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
  };
  try {
    if (!floor.empty()) set_param("floor", floor);
    if (!dirt.empty()) set_param("dirt", dirt);
    if (seed >= 0) set_param("seed", std::to_string(seed));
    if (frames >= 0) set_param("frame_count", std::to_string(frames));
    for (const auto& s : sets) {
      const auto eq = s.find('=');
      if (eq == std::string::npos)
        throw std::invalid_argument("--set '" + s + "': expected name=value");
      set_param(s.substr(0, eq), s.substr(eq + 1));
    }
    synth_params_from(params);  // the combination
  } catch (const std::invalid_argument& e) {
    std::cerr << "dirtflow synth: " << e.what() << "\n";
    return 2;
  }
  const stages::SynthParams base = synth_params_from(params);

  if (!preview.empty()) {
    const cv::Mat sheet = stages::render_contact_sheet(base);
    std::vector<uchar> png;
    cv::imencode(".png", sheet, png);
    stages::write_file_atomically(preview, std::string(png.begin(), png.end()));
    std::cout << "contact sheet: " << preview << " (" << sheet.cols << "x" << sheet.rows << ")\n";
  }
  if (out.empty()) return 0;

  if (!all) {
    write_scene_folder(base, out);
    std::cout << "scene " << base.scene_name() << ": " << base.frame_count << " frames in " << out
              << "\n";
    return 0;
  }
  // Every floor x dirt group, and an index in the 2012 tool's format.
  fs::create_directories(out);
  std::string index = fs::absolute(out).string() + "\n";
  int count = 0;
  std::string lines;
  for (auto f : stages::kAllFloorTypes) {
    for (auto d : stages::kAllDirtGroups) {
      stages::SynthParams p = base;
      p.floor = f;
      p.dirt = d;
      const std::string name = p.scene_name();
      write_scene_folder(p, fs::path(out) / name);
      lines += name + " 0.0 0.0\n";
      ++count;
      std::cout << "scene " << name << " written\n";
    }
  }
  index += std::to_string(count) + "\n" + lines;
  stages::write_file_atomically(fs::path(out) / "dirt_database.txt", index);
  std::cout << count << " scenes and dirt_database.txt in " << out << "\n";
  return 0;
}

}  // namespace

void register_synth_command(Registry& registry) {
  CommandSpec cmd;
  cmd.name = "synth";
  cmd.summary =
      "write synthetic dirty-floor scenes as sequence folders, or a contact sheet (--preview)";
  cmd.run = run_synth;
  registry.add_command(std::move(cmd));
}

}  // namespace dirtflow::plugins
