#include <dirtflow/output_lock.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

namespace dirtflow {

namespace fs = std::filesystem;

OutputFolderLock::OutputFolderLock(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec)
    throw std::runtime_error("cannot create output folder '" + folder.string() + "': " + ec.message());
  const fs::path file = folder / kFileName;
  // O_CLOEXEC: a program the run starts (eval's plot script) must not inherit the lock and
  // keep holding it after dirtflow has exited.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error("cannot create the lock file '" + file.string() +
                             "' of the output folder: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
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
