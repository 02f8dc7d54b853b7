// Atomic file output: every file dirtflow writes (the io stage's maps and detections, the
// command line's --stats) goes through here.
//
// write_file_atomically writes the bytes to a temporary file in the same folder
// (".<name>.tmp-<pid>-<n>"), flushes it to disk and renames it over `path`, so a
// reader never sees a half-written file and a crash leaves the old file (or none).
// AtomicFileStream is the streaming form (used by the JSON Lines writer): it
// appends to the temporary file and renames on commit().
//
// A static library of its own (dirtflow_atomic_file), below both the engine's command line and
// the stages, so neither depends on the other for it.
#pragma once

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dirtflow {

/// A file could not be written. The message is "path: reason".
class OutputError : public std::runtime_error {
 public:
  OutputError(const std::filesystem::path& path, const std::string& what)
      : std::runtime_error(path.string() + ": " + what) {}
};

/// Writes `bytes` to `path` atomically. Throws OutputError("path: reason").
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// Temporary file beside `path`, renamed over it on commit(). The destructor of an
/// uncommitted stream removes the temporary file (nothing appears at `path`).
class AtomicFileStream {
 public:
  AtomicFileStream() = default;
  explicit AtomicFileStream(const std::filesystem::path& path);  ///< throws OutputError
  ~AtomicFileStream();
  AtomicFileStream(const AtomicFileStream&) = delete;
  AtomicFileStream& operator=(const AtomicFileStream&) = delete;
  AtomicFileStream(AtomicFileStream&& other) noexcept;
  AtomicFileStream& operator=(AtomicFileStream&& other) noexcept;

  bool is_open() const { return file_ != nullptr; }
  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temporary_path() const { return tmp_path_; }
  void write(std::string_view bytes);  ///< throws OutputError
  void flush();                        ///< to the OS (not fsync)
  void commit();                       ///< fsync, close, rename; throws OutputError
  void discard();                      ///< close and remove the temporary file

 private:
  std::filesystem::path path_, tmp_path_;
  std::FILE* file_ = nullptr;
};

/// A fresh temporary name beside `path` (same folder, so rename is atomic).
std::filesystem::path temporary_path_for(const std::filesystem::path& path);

}  // namespace dirtflow
