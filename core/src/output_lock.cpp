#include <dirtflow/log.h>
#include <dirtflow/output_lock.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>

namespace dirtflow {

namespace fs = std::filesystem;

namespace {

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The pid a temporary's name carries, or -1.
pid_t writer_pid(const std::string& name) {
  const std::string_view rest = std::string_view(name).substr(name.rfind(".tmp-") + 5);
  const std::string digits(rest.substr(0, rest.find('-')));
  return digits.size() < 10 ? static_cast<pid_t>(std::stol(digits)) : -1;
}

// Under the lock no other dirtflow process writes into `folder`, and this one has not started
// writing: a temporary there whose writer is no longer running belongs to a run that ended
// before its rename. A subfolder with a lock of its own is another run's output folder (`--out
// a` and `--out a/b` are two folders) and is left alone.
std::size_t remove_abandoned_temporaries(const fs::path& folder) {
  std::size_t removed = 0;
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_directory(ec) && !it->is_symlink(ec) &&
        fs::exists(it->path() / OutputFolderLock::kFileName, ec)) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(ec) || it->is_symlink(ec)) continue;
    const std::string name = it->path().filename().string();
    if (!is_atomic_write_temporary(name)) continue;
    const pid_t pid = writer_pid(name);
    if (pid > 0 && (::kill(pid, 0) == 0 || errno != ESRCH)) continue;  // its writer still runs
    std::error_code remove_error;
    if (fs::remove(it->path(), remove_error)) {
      ++removed;
      engine_logger()->info("removed {}, left by an interrupted earlier run", it->path().string());
    }
  }
  return removed;
}

}  // namespace

bool is_atomic_write_temporary(const std::string& name) {
  // "." + file name + ".tmp-" + pid + "-" + counter (temporary_path_for in atomic_file.cpp).
  const std::size_t tag = name.rfind(".tmp-");
  if (name.size() < 2 || name[0] != '.' || tag == std::string::npos || tag < 2) return false;
  const std::string_view rest = std::string_view(name).substr(tag + 5);
  const std::size_t dash = rest.find('-');
  return dash != std::string_view::npos && all_digits(rest.substr(0, dash)) &&
         all_digits(rest.substr(dash + 1));
}

OutputFolderLock::OutputFolderLock(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec)
    throw std::runtime_error("cannot create output folder '" + folder.string() +
                             "': " + ec.message());
  const fs::path file = folder / kFileName;
  // O_CLOEXEC: a program the run starts (eval's plot script) must not inherit the lock and
  // keep holding it after dirtflow has exited.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error("cannot create the lock file '" + file.string() +
                             "' of the output folder: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
    remove_abandoned_temporaries(folder);
    return;
  }
  const int err = errno;
  ::close(fd_);
  fd_ = -1;
  if (err == EWOULDBLOCK)
    throw OutputFolderBusy("output folder '" + folder.string() +
                           "' is in use: another dirtflow run holds its lock (" + file.string() +
                           "); wait for it to finish or give another --out");
  throw std::runtime_error("cannot lock the output folder '" + folder.string() + "' (" +
                           file.string() + "): " + std::strerror(err));
}

OutputFolderLock::~OutputFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the lock
}

}  // namespace dirtflow
