// One run at a time per output folder.
//
// Two dirtflow processes writing into one folder would mix their files (one run's map beside
// the other's detections, each overwriting the other's). So `dirtflow run` and `dirtflow eval`
// take an advisory lock (flock) on `<folder>/.dirtflow.lock` before their first frame and keep
// it until they exit; a second process refuses at once instead of waiting. The kernel releases
// the lock when the process ends, however it ends, so a crash never leaves a folder locked.
//
// Outputs are written to temporaries (".<name>.tmp-<pid>-<n>", atomic_file.h) and renamed; a
// run killed while writing (SIGKILL, power loss) leaves its temporary behind. Whoever holds the
// lock is the only writer in the folder, so taking the lock removes such leftovers.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace dirtflow {

/// Another process holds the lock of the output folder. The message names the folder.
class OutputFolderBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The lock of one output folder, held while this object lives.
class OutputFolderLock {
 public:
  /// The lock file's name inside the folder. It stays there after the run: removing it would
  /// let a third process lock a new file while a second still holds the old one.
  static constexpr const char* kFileName = ".dirtflow.lock";

  /// Creates `folder` if needed and takes its lock without waiting, then removes the
  /// temporaries that interrupted earlier runs left in the folder and its subfolders (those whose
  /// writing process is gone; links and subfolders with a lock of their own are not entered).
  /// Throws OutputFolderBusy when another process holds the lock, std::runtime_error (naming the
  /// path) when the folder or the lock file cannot be made.
  explicit OutputFolderLock(const std::filesystem::path& folder);

  ~OutputFolderLock();
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Is `name` a temporary of AtomicFileStream (".<name>.tmp-<pid>-<n>")?
bool is_atomic_write_temporary(const std::string& name);

}  // namespace dirtflow
