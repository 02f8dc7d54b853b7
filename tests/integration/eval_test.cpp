// `dirtflow eval` end to end, as a process: synthetic scenes through graphs/default.yaml, the
// accuracy the issue asks for (IPA cell metric at the fixed T_d: recall >= 0.85, precision
// >= 0.5; items found >= 80 %), and bad input reported per scene (missing scene, labels outside
// the grid, a scene whose every frame is skipped) with the rest still evaluated.
//
// Built twice: eval_command_test (default label, a small set) and eval_command_large_test (label
// `eval`, more floors, groups and frames; define DIRTFLOW_EVAL_LARGE).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("dirtflow_eval_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

int run(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string("cd '") + DIRTFLOW_SOURCE_DIR + "' && '" + DIRTFLOW_EXE +
                          "' " + args + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

const nlohmann::json& group(const nlohmann::json& graph, const std::string& kind,
                            const std::string& key) {
  for (const auto& g : graph["groups"])
    if (g["kind"] == kind && g["key"] == key) return g;
  throw std::runtime_error("no group " + kind + " " + key);
}

TEST(EvalCommand, DefaultGraphOnSyntheticScenes) {
#ifdef DIRTFLOW_EVAL_LARGE
  const std::string scenes =
      "--floors carpet,corridor,kitchen,linoleum,office "
      "--groups paper1,fuzz,food,stones,clean --frames 60";
#else
  const std::string scenes = "--floors office,kitchen --groups paper2,leaves --frames 30";
#endif
  const fs::path out = temp_dir("default");
  const int rc = run("eval --graph graphs/default.yaml --synthetic " + scenes +
                         " --thresholds 0.1,0.15,0.3 --no-plots --out '" + out.string() + "'",
                     out / "log.txt");
  ASSERT_EQ(rc, 0) << read(out / "log.txt");
  const auto json = nlohmann::json::parse(read(out / "eval.json"));
  ASSERT_EQ(json.size(), 1u);
  const auto& all = group(json[0], "all", "all");
  const auto& op = all["fixed"]["ipa_at_operating"];
  const auto& obj = all["fixed"]["objects"];
  const double recall = op["recall"], precision = op["precision"];
  const double found = obj["found_fraction"];
  std::cout << "default.yaml on " << all["scenes"] << " synthetic scenes, " << all["frames"]
            << " frames, the graph's own T_d, T_c " << op["cell_threshold"] << " %: IPA recall "
            << recall << ", precision " << precision << "; items found " << obj["found"] << "/"
            << obj["items"] << " (" << found << "), false alarms/m^2 " << obj["false_alarms_per_m2"]
            << "\n";
  // Issue 6's targets: recall >= 0.85, precision >= 0.5, items found >= 80 %.
  EXPECT_GE(recall, 0.85);
  EXPECT_GE(precision, 0.5);
  EXPECT_GE(found, 0.8);
  // Every output is there.
  for (const char* f : {"curves.csv", "objects.csv", "scenes.csv", "items.csv", "summary.md"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_TRUE(fs::exists(out / "default" / "office-paper1" / "office-paper1-gt.map") ||
              fs::exists(out / "default" / "office-paper2" / "office-paper2-gt.map"));
  const std::string summary = read(out / "summary.md");
  EXPECT_NE(summary.find("scenes counted"), std::string::npos);
}

#ifndef DIRTFLOW_EVAL_LARGE
// A database index of sequence folders: one good, one missing, one with a label outside the
// grid, one whose every frame is skipped (no depth at all).
TEST(EvalCommand, BadScenesAreReportedAndTheRestEvaluated) {
  const fs::path out = temp_dir("bad");
  const fs::path data = out / "data";
  for (const char* scene : {"office-paper2", "kitchen-fuzz", "linoleum-stones"}) {
    const std::string floor = std::string(scene).substr(0, std::string(scene).find('-'));
    const std::string dirt = std::string(scene).substr(std::string(scene).find('-') + 1);
    ASSERT_EQ(run("synth --floor " + floor + " --dirt " + dirt + " --frames 12 --out '" +
                      (data / scene).string() + "'",
                  out / "synth.txt"),
              0)
        << read(out / "synth.txt");
  }
  // kitchen-fuzz: one more label far outside the grid.
  {
    std::string labels = read(data / "kitchen-fuzz" / "labels.xml");
    const std::string rect =
        "<taggedRectangle center_x=\"90\" center_y=\"90\" center_z=\"0\" width_x=\"90.01\" "
        "width_y=\"90\" width_z=\"0\" height_x=\"90\" height_y=\"90.01\" height_z=\"0\" "
        "text=\"lost pebble\" />\n";
    const auto at = labels.find("</taggedRectangles>");
    ASSERT_NE(at, std::string::npos);
    labels.insert(at, rect);
    std::ofstream(data / "kitchen-fuzz" / "labels.xml") << labels;
  }
  // linoleum-stones: every depth image empty -> every frame skipped.
  for (const auto& e : fs::directory_iterator(data / "linoleum-stones" / "depth")) {
    cv::Mat d = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    d.setTo(0);
    cv::imwrite(e.path().string(), d);
  }
  std::ofstream(data / "dirt_database.txt")
      << data.string() << "\n4\noffice-paper2 0.0 0.0\nkitchen-fuzz 0.0 0.0\n"
      << "linoleum-stones 0.0 0.0\ncorridor-food 0.0 0.0\n";

  const int rc = run(
      "eval --graph graphs/default.yaml --input '" + (data / "dirt_database.txt").string() +
          "' --thresholds 0.15 --no-plots --no-pictures --out '" + (out / "eval").string() + "'",
      out / "log.txt");
  const std::string log = read(out / "log.txt");
  EXPECT_EQ(rc, 1) << log;  // some scenes were not counted
  const std::string summary = read(out / "eval" / "summary.md");
  std::cout << summary;
  EXPECT_NE(summary.find("2 of 4 scenes counted"), std::string::npos) << summary;
  EXPECT_NE(summary.find("corridor-food: "), std::string::npos);
  EXPECT_NE(summary.find("does not exist"), std::string::npos);
  EXPECT_NE(summary.find("linoleum-stones: every frame was skipped"), std::string::npos);
  EXPECT_NE(summary.find("lost pebble"), std::string::npos);
  const auto json = nlohmann::json::parse(read(out / "eval" / "eval.json"));
  EXPECT_EQ(group(json[0], "all", "all")["scenes"], 2);
}

// A scene folder whose name is not UTF-8: `run --stats` aborted on it (nlohmann's
// type_error 316) and eval lost eval.json and summary.md. Now the bytes become U+FFFD in the
// JSON and both reports are written.
TEST(EvalCommand, AScenePathThatIsNotUtf8KeepsEveryReport) {
  const fs::path out = temp_dir("not_utf8");
  const fs::path scene = out / "caf\xff\xfe";  // bytes that are no UTF-8 sequence
  ASSERT_EQ(run("synth --floor kitchen --dirt food --frames 3 --out '" + scene.string() + "'",
                out / "synth.txt"),
            0)
      << read(out / "synth.txt");
  const fs::path run_out = out / "run";
  ASSERT_EQ(run("run graphs/default.yaml --input '" + scene.string() + "' --out '" +
                    run_out.string() + "' --stats '" + (run_out / "stats.json").string() + "'",
                out / "run.txt"),
            0)
      << read(out / "run.txt");
  const auto stats = nlohmann::json::parse(read(run_out / "stats.json"));
  EXPECT_NE(stats.dump().find("caf\xef\xbf\xbd"), std::string::npos) << stats.dump();

  const int rc = run("eval --graph graphs/default.yaml --input '" + scene.string() +
                         "' --thresholds 0.15 --no-plots --no-pictures --out '" +
                         (out / "eval").string() + "'",
                     out / "log.txt");
  EXPECT_EQ(rc, 0) << read(out / "log.txt");
  const auto json = nlohmann::json::parse(read(out / "eval" / "eval.json"));
  EXPECT_EQ(group(json[0], "all", "all")["scenes"], 1);
  EXPECT_NE(read(out / "eval" / "summary.md").find("1 of 1 scenes counted"), std::string::npos)
      << read(out / "eval" / "summary.md");
  // Nothing was written beside the output folders.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"caf\xff\xfe", "eval", "log.txt", "run", "run.txt",
                                             "synth.txt"}));
  fs::remove_all(out);
}

// Two scenes of one name ran side by side (--jobs 2) into one folder, <out>/<graph>/<name>,
// writing the same .map files; a folder named ".." wrote into <out>/<graph>/.. . Now the second
// is called <name>-2 and ".." is reported and not run.
TEST(EvalCommand, EveryScenesFilesGoToAFolderOfItsOwn) {
  const fs::path out = temp_dir("same_names");
  for (const char* copy : {"a", "b"}) {
    ASSERT_EQ(run("synth --floor kitchen --dirt food --frames 3 --seed " +
                      std::string(copy[0] == 'a' ? "1" : "2") + " --out '" +
                      (out / copy / "kitchen-food").string() + "'",
                  out / "synth.txt"),
              0)
        << read(out / "synth.txt");
  }
  fs::create_directories(out / "a" / "sub");
  const fs::path eval = out / "eval";
  const int rc = run(
      "eval --graph graphs/default.yaml --jobs 2 --thresholds 0.15 --no-plots --out '" +
          eval.string() + "' --input '" + (out / "a" / "kitchen-food").string() + "' '" +
          (out / "b" / "kitchen-food").string() + "' '" + (out / "a" / "sub" / "..").string() + "'",
      out / "log.txt");
  const std::string log = read(out / "log.txt");
  EXPECT_EQ(rc, 1) << log;  // the ".." scene was not counted
  EXPECT_NE(
      log.find("this one (" + (out / "b" / "kitchen-food").string() + ") is called kitchen-food-2"),
      std::string::npos)
      << log;
  const std::string summary = read(eval / "summary.md");
  EXPECT_NE(summary.find("2 of 3 scenes counted"), std::string::npos) << summary;
  EXPECT_NE(summary.find("scene '..' (" + (out / "a" / "sub" / "..").string() +
                         "): not a folder name inside --out; skipped"),
            std::string::npos)
      << summary;
  for (const char* scene : {"kitchen-food", "kitchen-food-2"}) {
    EXPECT_TRUE(fs::exists(eval / "default" / scene / "map.png")) << scene;
    EXPECT_TRUE(fs::exists(eval / "default" / scene / (std::string(scene) + "-gt.map"))) << scene;
  }
  // The two scenes' maps differ (other seeds): neither overwrote the other's.
  EXPECT_NE(read(eval / "default" / "kitchen-food" / "kitchen-food-gt.map"),
            read(eval / "default" / "kitchen-food-2" / "kitchen-food-2-gt.map"));
  // Nothing landed in <out>/default's parent from the ".." scene but the reports.
  for (const auto& e : fs::directory_iterator(eval))
    EXPECT_EQ(e.path().extension() == ".map", false) << e.path();
  fs::remove_all(out);
}

// Values the command must refuse before running anything (exit 2, the option named).
TEST(EvalCommand, BadCommandLineValuesAreUsageErrors) {
  const fs::path out = temp_dir("usage");
  for (const char* bad : {"--jobs -1", "--jobs 100000", "--thresholds 0.1,,0.2", "--frames -5",
                          "--photo-floors everything"}) {
    const int rc = run(std::string("eval --synthetic --floors office --groups clean ") + bad +
                           " --out '" + (out / "eval").string() + "'",
                       out / "log.txt");
    const std::string log = read(out / "log.txt");
    EXPECT_EQ(rc, 2) << bad << "\n" << log;
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(log.find(option == "--photo-floors" ? "tune, test or all" : option),
              std::string::npos)
        << bad << "\n"
        << log;
  }
  EXPECT_FALSE(fs::exists(out / "eval" / "summary.md"));
}
#endif

}  // namespace
