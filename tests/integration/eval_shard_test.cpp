// `dirtflow eval --shard K/N` + `dirtflow eval merge`, as processes: a small study (2 graphs x
// 2 values of a --sweep x 4 synthetic scenes, 4 frames each) run as one process whose variants
// read every scene themselves (--separate-reads) and as 3 shards whose variants share each
// scene's read, merged; the reports must be byte-identical. The merge must refuse a missing
// shard, a shard of another study and a shard given twice, naming them; a shard that did not
// count a scene fails, naming it, and leaves no result; --sweep and --shard refuse bad values
// before running anything.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

int run(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string("cd '") + DIRTFLOW_SOURCE_DIR + "' && '" + DIRTFLOW_EXE +
                          "' " + args + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

const std::string kStudy =
    "eval --compare graphs/default.yaml graphs/ipa2013.yaml --sweep lines.thickness_px=7,13 "
    "--synthetic --floors office,kitchen --groups paper2,clean --frames 4 --thresholds 0.1,0.15 "
    "--no-plots --no-pictures";

fs::path shard(const fs::path& dir, int k) { return dir / ("shard-" + std::to_string(k)); }
std::string shards(const fs::path& dir, std::initializer_list<int> ks) {
  std::string s;
  for (int k : ks) s += " '" + shard(dir, k).string() + "'";
  return s;
}

// One test, because CTest runs every test in a process of its own and the study is what takes
// the time (about 15 s for one run and as much for the shards on two cores).
TEST(EvalShardCommand, ThreeShardsMergedEqualOneRunAndBadMergesAreRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("dirtflow_eval_shard_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path one = dir / "one";
  ASSERT_EQ(run(kStudy + " --separate-reads --out '" + one.string() + "'", dir / "one.log"), 0)
      << read(dir / "one.log");
  // 4 variants x 4 scenes x 4 frames, each frame read by every variant.
  EXPECT_THAT(
      read(dir / "one.log"),
      HasSubstr("every run reads its scene)\nframes read from the sources: 64 for 64 frame runs"));
  for (int k = 1; k <= 3; ++k) {
    const fs::path log = dir / ("shard" + std::to_string(k) + ".log");
    ASSERT_EQ(
        run(kStudy + " --shard " + std::to_string(k) + "/3 --out '" + shard(dir, k).string() + "'",
            log),
        0)
        << read(log);
    EXPECT_TRUE(fs::exists(shard(dir, k) / "eval_shard.json"));
    // 16 tasks, scene-major: shard 1 holds scene 1's 4 variants and scene 2's first, which
    // read each scene once.
    if (k == 1) {
      EXPECT_THAT(read(log), HasSubstr("a scene's variants share its read)\nframes read from the "
                                       "sources: 8 for 20 frame runs"));
    }
    // A shard writes only its partial results (and its scenes' map files).
    EXPECT_FALSE(fs::exists(shard(dir, k) / "summary.md"));
  }

  {
    SCOPED_TRACE("the merge equals the one run");
    const fs::path merged = dir / "merged";
    ASSERT_EQ(
        run("eval merge" + shards(dir, {3, 1, 2}) + " --no-plots --out '" + merged.string() + "'",
            dir / "merge.log"),
        0)
        << read(dir / "merge.log");
    const std::string summary = read(one / "summary.md");
    // 2 graphs x 2 values of the sweep: four variants, named after the value.
    for (const char* name : {"default[lines.thickness_px=7]", "default[lines.thickness_px=13]",
                             "ipa2013[lines.thickness_px=7]", "ipa2013[lines.thickness_px=13]"})
      EXPECT_THAT(summary, HasSubstr(std::string("## ") + name + "\n\nFixed T_d = ")) << name;
    EXPECT_THAT(summary, HasSubstr("4 of 4 scenes counted"));
    for (const char* f :
         {"summary.md", "curves.csv", "objects.csv", "scenes.csv", "items.csv", "eval.json"}) {
      ASSERT_TRUE(fs::exists(merged / f)) << f;
      EXPECT_TRUE(read(one / f) == read(merged / f))
          << f << " differs between one run and the merge";
    }
    // The scenes' 2012 files come along from the shards' folders.
    const fs::path map = fs::path("ipa2013[lines.thickness_px=13]") / "kitchen-clean" /
                         "kitchen-clean-dt0.15-pv.map";
    ASSERT_TRUE(fs::exists(one / map));
    EXPECT_EQ(read(one / map), read(merged / map));
  }

  {
    SCOPED_TRACE("a missing shard");
    const int rc =
        run("eval merge" + shards(dir, {1, 2}) + " --out '" + (dir / "m1").string() + "'",
            dir / "m1.log");
    const std::string log = read(dir / "m1.log");
    EXPECT_EQ(rc, 2) << log;
    // 16 tasks: shard 3/3 holds the last 6 (scene-major): kitchen-paper2 of the ipa2013
    // variants and kitchen-clean of all four.
    EXPECT_THAT(log, HasSubstr("shard 3/3 is missing (no file given for it): its 6 task(s) "
                               "kitchen-paper2 of ipa2013[lines.thickness_px=7], "));
    EXPECT_THAT(log, HasSubstr("kitchen-clean of ipa2013[lines.thickness_px=13]"));
    EXPECT_FALSE(fs::exists(dir / "m1" / "summary.md"));
    // A folder whose shard never finished is named too, with what it should have held.
    fs::create_directories(dir / "unfinished");
    EXPECT_EQ(run("eval merge" + shards(dir, {1, 2}) + " '" + (dir / "unfinished").string() +
                      "' --out '" + (dir / "m1").string() + "'",
                  dir / "m1.log"),
              2);
    EXPECT_THAT(read(dir / "m1.log"), HasSubstr((dir / "unfinished" / "eval_shard.json").string() +
                                                ": no shard file (did that shard finish?)"));
  }

  {
    SCOPED_TRACE("a shard of another study, a shard twice");
    // Shard 3 as another study would have written it: another --set.
    auto json = nlohmann::json::parse(read(shard(dir, 3) / "eval_shard.json"));
    json["study"]["set"] = {"lines.votes=81"};
    fs::create_directories(dir / "other");
    std::ofstream(dir / "other" / "eval_shard.json") << json.dump();
    int rc = run("eval merge" + shards(dir, {1, 2}) + " '" + (dir / "other").string() +
                     "' --out '" + (dir / "m2").string() + "'",
                 dir / "m2.log");
    std::string log = read(dir / "m2.log");
    EXPECT_EQ(rc, 2) << log;
    EXPECT_THAT(log, HasSubstr((dir / "other" / "eval_shard.json").string() +
                               " (shard 3/3) belongs to another study than " +
                               (shard(dir, 1) / "eval_shard.json").string() +
                               " (shard 1/3): study.set: 0 vs 1 entries"));
    rc = run("eval merge" + shards(dir, {1, 2, 2, 3}) + " --out '" + (dir / "m2").string() + "'",
             dir / "m2.log");
    log = read(dir / "m2.log");
    EXPECT_EQ(rc, 2) << log;
    EXPECT_THAT(log, HasSubstr("shard 2/3 given twice: "));
    EXPECT_FALSE(fs::exists(dir / "m2" / "summary.md"));
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// A shard that ran but could not count a scene (here: its bag is missing) exits 1 naming the
// scene and writes its results as eval_shard.incomplete.json, not eval_shard.json, so that a
// scheduler's "has a result" test sends it again; an earlier attempt's eval_shard.json is gone;
// the merge names the scene.
TEST(EvalShardCommand, AShardWithAnUncountedSceneFailsAndHasNoResult) {
  const fs::path dir =
      fs::temp_directory_path() / ("dirtflow_eval_uncounted_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path out = dir / "shard-1";
  fs::create_directories(out);
  std::ofstream(out / "eval_shard.json") << "an earlier attempt's result";
  const fs::path bag = dir / "kitchen-paper2.bag";
  const int rc =
      run("eval --input '" + bag.string() + "' --shard 1/1 --no-plots --out '" + out.string() + "'",
          dir / "shard.log");
  const std::string log = read(dir / "shard.log");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_THAT(log, HasSubstr("dirtflow eval: shard 1/1 failed: 1 scene run(s) not counted, so it "
                             "has no eval_shard.json (run it again once the cause is fixed):\n"
                             "  default kitchen-paper2: " +
                             bag.string() + " does not exist"));
  EXPECT_FALSE(fs::exists(out / "eval_shard.json"));
  ASSERT_TRUE(fs::exists(out / "eval_shard.incomplete.json"));

  const int merge_rc =
      run("eval merge '" + out.string() + "' --out '" + (dir / "merged").string() + "'",
          dir / "merge.log");
  const std::string merge_log = read(dir / "merge.log");
  EXPECT_EQ(merge_rc, 2) << merge_log;
  EXPECT_THAT(merge_log,
              HasSubstr((out / "eval_shard.incomplete.json").string() +
                        ": shard 1/1 ran but did not count every scene; run it again once the "
                        "cause is fixed:\n    default kitchen-paper2: " +
                        bag.string() + " does not exist"));
  EXPECT_FALSE(fs::exists(dir / "merged" / "summary.md"));
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// Refused before anything runs (exit 2, the argument named).
TEST(EvalShardCommand, BadSweepAndShardValuesAreUsageErrors) {
  const fs::path dir =
      fs::temp_directory_path() / ("dirtflow_eval_sweep_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::pair<const char*, const char*> cases[] = {
      {"--sweep lines.thickness_px=7,0",
       "--sweep 'lines.thickness_px=7,0' (value 0): error: node 'lines': parameter 'thickness_px': "
       "0 is below the minimum 1"},
      {"--sweep nosuch.x=1", "--sweep 'nosuch.x=1' (value 1): error: unknown node 'nosuch'"},
      // A value the schema accepts but that leaves the graph invalid: the variant is refused.
      {"--sweep normalise.input=saliency,no_such_slot",
       "error: node 'normalise' reads slot 'no_such_slot' (dirtflow::slots::SaliencyOutput) but "
       "no upstream node writes it (in the variant normalise.input=no_such_slot)"},
      {"--sweep lines.votes=1,1", "--sweep 'lines.votes=1,1': value '1' given twice"},
      {"--sweep lines.votes", "--sweep 'lines.votes': expected node.param=v1,v2,..."},
      {"--sweep lines.votes=3 --set lines.votes=4", "lines.votes is also given by --set"},
      {"--sweep lines.votes=3 --sweep lines.votes=4", "lines.votes is swept twice"},
      {"--shard 4/3", "--shard: '4/3': need 1 <= K <= N"},
      {"--shard 2", "--shard: '2' is not K/N"},
      {"--threads 0", "--threads"},
  };
  for (const auto& [args, message] : cases) {
    const int rc = run(std::string("eval --synthetic --floors office --groups clean ") + args +
                           " --out '" + (dir / "out").string() + "'",
                       dir / "log.txt");
    const std::string log = read(dir / "log.txt");
    EXPECT_EQ(rc, 2) << args << "\n" << log;
    EXPECT_THAT(log, HasSubstr(message)) << args;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.md"));
  fs::remove_all(dir);
}

}  // namespace
