// Helpers for the fuzz targets (tests/fuzz/*_fuzzer.cpp).
//
// Every target is a libFuzzer entry point, LLVMFuzzerTestOneInput, built two ways: with clang
// and -fsanitize=fuzzer (the `fuzz` preset, scripts/fuzz.sh) to search for new inputs, and with
// the normal compiler against fuzz_replay_main.cpp, which feeds it every file of its committed
// corpus as a plain test. A target catches the errors its reader documents for bad input (the
// io stage's InputError, the graph loader's ConfigError) and nothing else: any other exception
// escapes LLVMFuzzerTestOneInput, which terminates the process, and so is reported like a crash.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace dirtflow::fuzz {

/// A folder of this process's own under the temp dir (TMPDIR), removed at a normal exit, for
/// readers that only take a file name. One per process, so parallel fuzzers never share files.
inline const std::filesystem::path& temp_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      path =
          std::filesystem::temp_directory_path() / ("dirtflow_fuzz_" + std::to_string(::getpid()));
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// Writes the input to temp_dir()/name (replacing the previous one) and returns its path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data,
                                         std::size_t size) {
  const std::filesystem::path path = temp_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) throw std::logic_error("fuzz: cannot write " + path.string());
  return path;
}

/// With DIRTFLOW_FUZZ_VERBOSE set (for looking at a corpus with the replay driver), what the
/// reader made of an input: "read: 3 labels", "refused: labels.xml:2: ...". Silent otherwise.
inline bool verbose() {
  static const bool on = std::getenv("DIRTFLOW_FUZZ_VERBOSE") != nullptr;
  return on;
}
inline void note_read(const std::string& what) {
  if (verbose()) std::fprintf(stderr, "  read: %s\n", what.c_str());
}
inline void note_refused(const std::exception& e) {
  if (verbose()) std::fprintf(stderr, "  refused: %s\n", e.what());
}

}  // namespace dirtflow::fuzz
