// Atomic file output: every file the io stage writes goes through here.
//
// write_file_atomically writes the bytes to a temporary file in the same folder
// (".<name>.tmp-<pid>-<n>"), flushes it to disk and renames it over `path`, so a
// reader never sees a half-written file and a crash leaves the old file (or none).
// AtomicFileStream is the streaming form (used by the JSON Lines writer): it
// appends to the temporary file and renames on commit().
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace dirtflow::stages {

/// Writes `bytes` to `path` atomically. Throws OutputError("path: reason").
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// Reads a whole file. Throws InputError("path: cannot open ...") when missing.
std::string read_file_bytes(const std::filesystem::path& path);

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

}  // namespace dirtflow::stages
