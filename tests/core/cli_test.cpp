// The `dirtflow` command line, run as a process: exit codes (0 ok, 1 runtime
// failure, 2 usage/configuration error), messages, statistics, signals.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs dirtflow with the engine's test plugins on its search path; `shell_setup` runs in the
// same shell first ("ulimit -f 0;").
Result dirtflow(const std::string& args, const std::string& shell_setup = "") {
  const std::string cmd =
      shell_setup + " DIRTFLOW_PLUGIN_PATH=" DIRTFLOW_TEST_PLUGIN_DIR " DIRTFLOW_LOG_LEVEL=warn " +
      std::string(DIRTFLOW_EXE) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dirtflow_cli_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

constexpr const char* kGoodGraph = R"(name: counting
threads: 2
max_in_flight: 4
source: {plugin: test_counter, params: {frames: 40}}
nodes:
  - {name: a, plugin: test_work, params: {writes: a, max_sleep_us: 100}}
  - {name: b, plugin: test_work, params: {reads: [a]}}
sinks:
  - {name: order, plugin: test_order}
)";

TEST_F(CliTest, ValidateAcceptsAGoodGraph) {
  const Result r = dirtflow("validate " + write("good.yaml", kGoodGraph));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok (graph 'counting', source test_counter, 3 nodes)"));
}

TEST_F(CliTest, ValidateReportsEveryErrorWithPositionAndExits2) {
  const std::string file = write("bad.yaml", R"(name: bad
max_inflight: 4
source: {plugin: test_counter}
nodes:
  - {name: a, plugin: test_wrok}
  - {name: b, plugin: test_work, params: {max_sleep_us: -5}}
)");
  const Result r = dirtflow("validate " + file);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(file + ":2:1: error: unknown key 'max_inflight'"));
  EXPECT_THAT(r.output, HasSubstr("did you mean 'max_in_flight'?"));
  EXPECT_THAT(r.output, HasSubstr(file + ":5:"));
  EXPECT_THAT(r.output, HasSubstr("unknown plugin 'test_wrok' (did you mean 'test_work'?)"));
  EXPECT_THAT(r.output, HasSubstr("parameter 'max_sleep_us': -5 is below the minimum 0"));
  EXPECT_THAT(r.output, HasSubstr("3 errors"));
}

TEST_F(CliTest, RunWritesStatisticsAndExits0) {
  const std::string stats = (dir_ / "stats.json").string();
  const Result r = dirtflow("run " + write("good.yaml", kGoodGraph) + " --out " +
                            (dir_ / "out").string() + " --stats " + stats);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("frames: 40 in, 40 done, 0 skipped, 0 failed"));
  EXPECT_THAT(r.output, Not(HasSubstr("\r")));  // no progress line when not on a terminal
  std::ifstream f(stats);
  std::stringstream json;
  json << f.rdbuf();
  EXPECT_THAT(json.str(), HasSubstr("\"frames_per_second\""));
  EXPECT_THAT(json.str(), HasSubstr("\"p99_ms\""));
  EXPECT_TRUE(fs::is_directory(dir_ / "out"));
}

// The names in a folder, sorted (temporaries included: they start with '.').
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string read_text(const fs::path& path) {
  std::ifstream f(path);
  std::stringstream text;
  text << f.rdbuf();
  return text.str();
}

TEST_F(CliTest, AFailedStatisticsWriteExits1AndKeepsThePreviousFile) {
  const std::string graph = write("good.yaml", kGoodGraph);
  const std::string stats = write("stats.json", "the previous run\n");
  // A file size limit of 0 stands in for a full disk: every byte written to a file fails.
  const Result r = dirtflow(
      "run " + graph + " --out " + (dir_ / "out").string() + " --stats " + stats, "ulimit -f 0;");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cannot write statistics: " + stats + ": write failed"));
  EXPECT_EQ(read_text(stats), "the previous run\n");
  EXPECT_EQ(names_in(dir_), (std::vector<std::string>{"good.yaml", "out", "stats.json"}));
}

TEST_F(CliTest, AStatisticsPathThatCannotBeWrittenIsRefusedBeforeTheRun) {
  const std::string graph = write("good.yaml", kGoodGraph);
  const fs::path out = dir_ / "out";
  const std::string missing = (dir_ / "no" / "such" / "stats.json").string();
  Result r = dirtflow("run " + graph + " --out " + out.string() + " --stats " + missing);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--stats '" + missing + "': the folder '" +
                                  (dir_ / "no" / "such").string() + "' does not exist"));
  EXPECT_THAT(r.output, Not(HasSubstr("frames:")));
  r = dirtflow("run " + graph + " --out " + out.string() + " --stats " + dir_.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--stats '" + dir_.string() + "': is a folder"));
  EXPECT_FALSE(fs::exists(out));  // the run never started
  EXPECT_EQ(names_in(dir_), std::vector<std::string>{"good.yaml"});
  // Inside the output folder, which the run creates, is fine.
  r = dirtflow("run " + graph + " --out " + out.string() + " --stats " +
               (out / "stats.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(read_text(out / "stats.json"), HasSubstr("\"frames_per_second\""));
}

TEST_F(CliTest, ASecondRunIntoALockedOutputFolderIsRefusedAtOnce) {
  const std::string graph = write("good.yaml", kGoodGraph);
  const fs::path out = dir_ / "out";
  const std::string stats = (dir_ / "stats.json").string();
  fs::create_directories(out);
  // This process stands for the first run: it holds the folder's lock.
  const int held = ::open((out / ".dirtflow.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
  Result r = dirtflow("run " + graph + " --out " + out.string() + " --stats " + stats);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("output folder '" + out.string() +
                                  "' is in use: another dirtflow run holds its lock"));
  EXPECT_THAT(r.output, Not(HasSubstr("frames:")));
  EXPECT_EQ(names_in(out), std::vector<std::string>{".dirtflow.lock"});
  EXPECT_FALSE(fs::exists(stats));
  ::close(held);  // the first run has ended
  r = dirtflow("run " + graph + " --out " + out.string() + " --stats " + stats);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(stats));
}

// The pid of a process that has ended.
pid_t ended_process() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  waitpid(pid, nullptr, 0);
  return pid;
}

// A run killed while writing (SIGKILL cannot be caught) leaves its ".<name>.tmp-<pid>-<n>"
// temporary behind; the next run into the folder removes such leftovers when it takes the lock,
// and nothing else: not a file that only looks alike, not one whose writer still runs, not one
// in a subfolder that is another run's output folder (it has a lock of its own).
TEST_F(CliTest, TheNextRunRemovesTemporariesAKilledRunLeftInTheOutputFolder) {
  const std::string graph = write("good.yaml", kGoodGraph);
  const fs::path out = dir_ / "out";
  fs::create_directories(out / "scene");
  fs::create_directories(out / "other_run");
  std::ofstream(out / "other_run" / ".dirtflow.lock");
  const std::string dead = std::to_string(ended_process());
  const std::string alive = std::to_string(getpid());
  const std::vector<fs::path> leftovers = {
      out / (".dirt_map.pgm.tmp-" + dead + "-0"),
      out / "scene" / (".detections.jsonl.tmp-" + dead + "-3")};
  const std::vector<fs::path> kept = {out / "notes.txt",
                                      out / ".notes.tmp-x-1",
                                      out / ".tmp-1-2",
                                      out / (".map.png.tmp-" + alive + "-0"),
                                      out / "other_run" / (".map.png.tmp-" + dead + "-1"),
                                      dir_ / (".beside.tmp-" + dead + "-1")};
  for (const auto& f : leftovers) std::ofstream(f) << "half written";
  for (const auto& f : kept) std::ofstream(f) << "the user's";
  const Result r = dirtflow("run " + graph + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const auto& f : leftovers) EXPECT_FALSE(fs::exists(f)) << f;
  for (const auto& f : kept) EXPECT_EQ(read_text(f), "the user's") << f;
}

TEST_F(CliTest, SetOverridesAreValidatedLikeTheFile) {
  const std::string graph = write("good.yaml", kGoodGraph);
  Result r = dirtflow("run " + graph + " --set a.max_sleep_us=-1 --out " + dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(
      r.output,
      HasSubstr(
          "--set 'a.max_sleep_us=-1': error: node 'a': parameter 'max_sleep_us': -1 is below the minimum 0"));
  r = dirtflow("run " + graph + " --set nosuch.x=1 --out " + dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("unknown node 'nosuch'"));
  r = dirtflow("run " + graph + " --set source.frames=7 --out " + dir_.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("frames: 7 in, 7 done"));
}

TEST_F(CliTest, FailedFramesExit1AndFailFastStopsEarly) {
  const std::string graph = write("good.yaml", kGoodGraph);
  Result r = dirtflow("run " + graph + " --set b.throw_every=10 --out " + dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("frames: 40 in, 36 done, 0 skipped, 4 failed"));
  EXPECT_THAT(r.output, HasSubstr("failed: frame 1 in node 'b': planned failure on frame 1"));
  r = dirtflow("run " + graph +
               " --set b.throw_every=10 --set source.frames=100000 --fail-fast --out " +
               dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("aborted: --fail-fast: frame 1 failed in node 'b'"));
}

TEST_F(CliTest, SourceFailureIsARuntimeError) {
  const Result r = dirtflow("run " + write("good.yaml", kGoodGraph) +
                            " --set source.fail_after=5 --out " + dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output,
              HasSubstr("source 'test_counter' failed after 5 frames: counter broke down"));
}

TEST_F(CliTest, SigintStopsTakingFramesFinishesAndExitsNonZero) {
  const std::string graph = write("long.yaml", kGoodGraph);
  const std::string stats = (dir_ / "stats.json").string();
  const std::string cmd =
      "DIRTFLOW_PLUGIN_PATH=" DIRTFLOW_TEST_PLUGIN_DIR " DIRTFLOW_LOG_LEVEL=warn exec " +
      std::string(DIRTFLOW_EXE) + " run " + graph + " --set source.frames=100000000 --stats " +
      stats + " --out " + (dir_ / "run_out").string() + " > " + (dir_ / "log.txt").string() +
      " 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // The output folder appears once the signal handlers are installed and frames
  // flow (loading plugins can take a while on a busy machine).
  for (int i = 0; i < 300 && !fs::exists(dir_ / "run_out"); ++i) usleep(50 * 1000);
  usleep(300 * 1000);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT);
  std::ifstream log(dir_ / "log.txt");
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("interrupted by signal 2"));
  EXPECT_TRUE(fs::exists(stats));  // outputs written after the graph drained
}

TEST_F(CliTest, ASecondSigintWhileStoppingExitsAtOnce) {
  const std::string graph = write("long.yaml", kGoodGraph);
  const std::string stats = (dir_ / "stats.json").string();
  // b's finish() takes 60 s, like an output writer stuck on a slow disk.
  const std::string cmd =
      "DIRTFLOW_PLUGIN_PATH=" DIRTFLOW_TEST_PLUGIN_DIR " DIRTFLOW_LOG_LEVEL=warn exec " +
      std::string(DIRTFLOW_EXE) + " run " + graph +
      " --set source.frames=100000000 --set b.finish_sleep_ms=60000 --stats " + stats + " --out " +
      (dir_ / "run_out").string() + " > " + (dir_ / "log.txt").string() + " 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 300 && !fs::exists(dir_ / "run_out"); ++i) usleep(50 * 1000);
  usleep(300 * 1000);
  kill(pid, SIGINT);  // stop taking frames; the run drains and reaches b's finish()
  usleep(700 * 1000);
  const auto second = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - second < std::chrono::seconds(5))
    usleep(20 * 1000);
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "still running 5 s after the second SIGINT";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT);
  EXPECT_THAT(read_text(dir_ / "log.txt"),
              HasSubstr("second signal; exiting now, outputs not written"));
  EXPECT_FALSE(fs::exists(stats));
  EXPECT_EQ(names_in(dir_ / "run_out"), std::vector<std::string>{".dirtflow.lock"});
}

TEST_F(CliTest, ABrokenLibraryInTheGraphsPluginPathIsNamedWithTheReason) {
  fs::create_directories(dir_ / "plugins");
  const fs::path text = dir_ / "plugins" / "libdirtflow_text.so";
  write("plugins/libdirtflow_text.so", std::string(200, 'x'));  // not a library at all
  const fs::path no_entry = dir_ / "plugins" / "libdirtflow_test_no_entry.so";
  fs::copy_file(fs::path(DIRTFLOW_TEST_PLUGIN_DIR) / "broken" / no_entry.filename(), no_entry);
  const std::string graph =
      write("with_path.yaml", "plugin_path: [plugins]\n" + std::string(kGoodGraph));
  const Result r = dirtflow("validate " + graph);
  EXPECT_EQ(r.exit_code, 0) << r.output;  // the graph needs neither library
  EXPECT_THAT(r.output,
              HasSubstr("plugin not loaded: " + text.string() +
                        ": cannot open plugin library: " + text.string() + ": invalid ELF header"));
  EXPECT_THAT(r.output,
              HasSubstr("plugin not loaded: " + no_entry.string() +
                        ": not a dirtflow plugin: it exports no 'dirtflow_plugin_descriptor'"));
}

TEST_F(CliTest, DescribeShowsParametersUnitsDefaultsAndSlots) {
  Result r = dirtflow("describe test_work");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("max_sleep_us: int in [0, 1000000] [us], default 200"));
  EXPECT_THAT(r.output, HasSubstr("slots depend on the parameters"));
  r = dirtflow("describe test_wrk");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output,
              HasSubstr("unknown plugin 'test_wrk' (did you mean 'test_work'?); available:"));
}

TEST_F(CliTest, PluginsListsLibrariesAndNodeTypes) {
  const Result r = dirtflow("plugins");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("test_nodes"));
  EXPECT_THAT(r.output, HasSubstr("test_order"));
  EXPECT_THAT(r.output, HasSubstr("[stateful]"));
}

TEST_F(CliTest, UsageErrorsExit2) {
  EXPECT_EQ(dirtflow("").exit_code, 2);
  EXPECT_EQ(dirtflow("frobnicate").exit_code, 2);
  EXPECT_EQ(dirtflow("run").exit_code, 2);
  EXPECT_EQ(dirtflow("--log-level loud plugins").exit_code, 2);
  const Result r = dirtflow("run /nonexistent/graph.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("/nonexistent/graph.yaml"));
}

TEST_F(CliTest, AnUnknownOrMissingSubcommandListsTheSubcommands) {
  Result r = dirtflow("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("dirtflow: unknown subcommand 'frobnicate'; subcommands: run, "
                                  "validate, plugins, describe"));
  r = dirtflow("--log-level warn valdiate g.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("unknown subcommand 'valdiate' (did you mean 'validate'?)"));
  r = dirtflow("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("dirtflow: no subcommand given; subcommands: run, validate"));
  // A misplaced option is still CLI11's to name.
  r = dirtflow("--threads 2 run g.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--threads"));
}

TEST_F(CliTest, CommandLineValuesAreCheckedLikeTheGraphFile) {
  const std::string graph = write("g.yaml", kGoodGraph);
  const std::string out = " --out " + (dir_ / "out").string();
  // Each was accepted silently (or crashed: --threads 100000) before; now exit 2, option named.
  for (const char* bad : {"--threads -1", "--threads 0", "--threads 100000", "--max-in-flight 0",
                          "--max-in-flight -1", "--max-frames 0", "--max-frames -1"}) {
    const Result r = dirtflow("run " + graph + out + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(std::string(bad).substr(0, std::string(bad).find(' ')))) << bad;
  }
  const Result empty_out = dirtflow("run " + graph + " --out ''");
  EXPECT_EQ(empty_out.exit_code, 2);
  EXPECT_THAT(empty_out.output, HasSubstr("--out must not be empty"));
  const Result empty_input = dirtflow("run " + graph + out + " --input ''");
  EXPECT_EQ(empty_input.exit_code, 2);
  EXPECT_THAT(empty_input.output, HasSubstr("--input must not be empty"));
  // The graph file's own limits: threads in [0, 256], max_in_flight in [1, 1024].
  std::string many = kGoodGraph;
  many.replace(many.find("threads: 2"), 10, "threads: 100000");
  const Result file = dirtflow("validate " + write("many.yaml", many));
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_THAT(file.output,
              HasSubstr("many.yaml:2:10: error: 'threads' must be an integer in [0, 256]"));
  // A good value still runs.
  EXPECT_EQ(
      dirtflow("run " + graph + out + " --threads 2 --max-in-flight 3 --max-frames 5").exit_code,
      0);
}

TEST_F(CliTest, ABadLogLevelInTheEnvironmentIsNamed) {
  const std::string cmd = "DIRTFLOW_PLUGIN_PATH=" DIRTFLOW_TEST_PLUGIN_DIR
                          " DIRTFLOW_LOG_LEVEL=bogus " +
                          std::string(DIRTFLOW_EXE) + " plugins 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string output;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) output.append(buf.data(), n);
  EXPECT_EQ(pclose(pipe), 0);
  EXPECT_THAT(output, HasSubstr("DIRTFLOW_LOG_LEVEL='bogus' is not a log level"));
}

}  // namespace
