#include "io/atomic_file.h"

#include "io/input_error.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace dirtflow::stages {
namespace fs = std::filesystem;

std::string regular_file_problem(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) return "file does not exist";
  if (fs::is_directory(status)) return "is a folder, expected a file";
  if (!fs::is_regular_file(status))
    return "is not a regular file (a FIFO, device or socket), expected a file";
  return {};
}

std::string_view without_utf8_bom(std::string_view text) {
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  if (text.substr(0, kBom.size()) == kBom) text.remove_prefix(kBom.size());
  return text;
}

std::string read_file_bytes(const fs::path& path) {
  if (const std::string why = regular_file_problem(path); !why.empty()) throw InputError(path, why);
  std::error_code ec;
  if (const std::uintmax_t size = fs::file_size(path, ec); !ec && size > kMaxReadFileBytes)
    throw InputError(path, "the file is " + std::to_string(size) + " bytes; more than " +
                               std::to_string(kMaxReadFileBytes) +
                               " is not a list or settings file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return std::move(ss).str();
}

}  // namespace dirtflow::stages
