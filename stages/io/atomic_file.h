// Atomic file output and whole-file reading for the io stage.
//
// The atomic writer itself (write_file_atomically, AtomicFileStream: a temporary
// ".<name>.tmp-<pid>-<n>" in the same folder, fsync, rename) lives in core's
// <dirtflow/atomic_file.h>, so the command line writes --stats the same way; it is named
// here in the stage's namespace, where every io writer uses it.
#pragma once

#include <dirtflow/atomic_file.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace dirtflow::stages {

using dirtflow::AtomicFileStream;
using dirtflow::temporary_path_for;
using dirtflow::write_file_atomically;

/// Largest file read_file_bytes reads (bytes). What it reads (frame lists, trajectories, label
/// and configuration files, database indexes) is kilobytes to a few megabytes even for an hour
/// of recording; a file beyond this is not one of them, and would be held in memory whole.
inline constexpr std::uintmax_t kMaxReadFileBytes = 64u << 20;

/// Reads a whole regular file of at most kMaxReadFileBytes. Throws InputError naming the path
/// when it is missing, a folder, not a regular file (a FIFO would block the read), larger, or
/// unreadable.
std::string read_file_bytes(const std::filesystem::path& path);

/// `text` without a leading UTF-8 byte order mark, which some Windows editors write at the start
/// of a text file (it would otherwise be part of the first line's first word).
std::string_view without_utf8_bom(std::string_view text);

/// Why `path` cannot be read as a file ("is a folder, ...", "is not a regular file ..."), or ""
/// for a regular file. Checked before opening, so a FIFO never blocks the reader.
std::string regular_file_problem(const std::filesystem::path& path);

}  // namespace dirtflow::stages
