// Errors of the io stage.
//
// InputError: a file dirtflow reads is missing, unreadable or malformed. The message
// always starts with "path:line: " (when a line is known, 1-based) or "path: ", so
// that editors and CI jump to the spot. OutputError: a file could not be written (core's,
// thrown by the atomic writer).
#pragma once

#include <dirtflow/atomic_file.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace dirtflow::stages {

class InputError : public std::runtime_error {
 public:
  /// Message "path: what".
  InputError(const std::filesystem::path& path, const std::string& what)
      : std::runtime_error(path.string() + ": " + what), path_(path) {}
  /// Message "path:line: what" (line 1-based).
  InputError(const std::filesystem::path& path, int line, const std::string& what)
      : std::runtime_error(path.string() + ":" + std::to_string(line) + ": " + what),
        path_(path),
        line_(line) {}

  const std::filesystem::path& path() const { return path_; }
  int line() const { return line_; }  ///< 0 when the error has no line

 private:
  std::filesystem::path path_;
  int line_ = 0;
};

using dirtflow::OutputError;

}  // namespace dirtflow::stages
