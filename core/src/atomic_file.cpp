#include <dirtflow/atomic_file.h>

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>
#include <utility>

namespace dirtflow {
namespace fs = std::filesystem;

fs::path temporary_path_for(const fs::path& path) {
  static std::atomic<unsigned long> counter{0};
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return folder / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                   std::to_string(counter.fetch_add(1)));
}

void write_file_atomically(const fs::path& path, std::string_view bytes) {
  AtomicFileStream out(path);
  out.write(bytes);
  out.commit();
}

AtomicFileStream::AtomicFileStream(const fs::path& path) : path_(path) {
  if (path.filename().empty()) throw OutputError(path, "not a file name");
  // The rename at the end would replace whatever is there: only ever a regular file (or a
  // link to one), never a device, a FIFO, a socket or a folder.
  std::error_code ec;
  const fs::file_status target = fs::status(path, ec);
  if (fs::exists(target) && !fs::is_regular_file(target))
    throw OutputError(path, fs::is_directory(target)
                                ? "is a folder; refusing to replace it with a file"
                                : "exists and is not a regular file (a device, FIFO or socket); "
                                  "refusing to replace it");
  tmp_path_ = temporary_path_for(path);
  file_ = std::fopen(tmp_path_.c_str(), "wb");
  if (!file_)
    throw OutputError(path, "cannot create " + tmp_path_.string() + ": " + std::strerror(errno));
}

AtomicFileStream::~AtomicFileStream() { discard(); }

AtomicFileStream::AtomicFileStream(AtomicFileStream&& o) noexcept
    : path_(std::move(o.path_)),
      tmp_path_(std::move(o.tmp_path_)),
      file_(std::exchange(o.file_, nullptr)) {}

AtomicFileStream& AtomicFileStream::operator=(AtomicFileStream&& o) noexcept {
  if (this != &o) {
    discard();
    path_ = std::move(o.path_);
    tmp_path_ = std::move(o.tmp_path_);
    file_ = std::exchange(o.file_, nullptr);
  }
  return *this;
}

void AtomicFileStream::write(std::string_view bytes) {
  if (!file_) throw OutputError(path_, "write on a closed file");
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw OutputError(path_, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFileStream::flush() {
  // A failed flush (disk full, file size limit) drops the buffered bytes and sets the error
  // flag: it must be an error now, or a later commit would rename a truncated file.
  if (file_ && std::fflush(file_) != 0)
    throw OutputError(path_, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFileStream::commit() {
  if (!file_) throw OutputError(path_, "commit on a closed file");
  // Nothing reaches the final name unless every byte did: a failed flush or fsync, or an
  // earlier failure the FILE remembers (ferror), removes the temporary and says why.
  int err = 0;
  auto failed = [&err] {
    if (err == 0) err = errno != 0 ? errno : EIO;
  };
  errno = 0;
  if (std::fflush(file_) != 0 || std::ferror(file_))
    failed();
  else if (::fsync(::fileno(file_)) != 0)
    failed();
  if (std::fclose(std::exchange(file_, nullptr)) != 0) failed();
  if (err != 0) {
    std::error_code ec;
    fs::remove(tmp_path_, ec);
    throw OutputError(path_, std::string("write failed: ") + std::strerror(err));
  }
  std::error_code ec;
  fs::rename(tmp_path_, path_, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp_path_, ignored);
    throw OutputError(path_, "cannot rename " + tmp_path_.string() + ": " + ec.message());
  }
}

void AtomicFileStream::discard() {
  if (!file_) return;
  std::fclose(std::exchange(file_, nullptr));
  std::error_code ec;
  fs::remove(tmp_path_, ec);
}

}  // namespace dirtflow
