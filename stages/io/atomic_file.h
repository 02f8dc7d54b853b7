// Atomic file output and whole-file reading for the io stage.
//
// The atomic writer itself (write_file_atomically, AtomicFileStream: a temporary
// ".<name>.tmp-<pid>-<n>" in the same folder, fsync, rename) lives in core's
// <dirtflow/atomic_file.h>, so the command line writes --stats the same way; it is named
// here in the stage's namespace, where every io writer uses it.
#pragma once

#include <dirtflow/atomic_file.h>

#include <filesystem>
#include <string>

namespace dirtflow::stages {

using dirtflow::AtomicFileStream;
using dirtflow::temporary_path_for;
using dirtflow::write_file_atomically;

/// Reads a whole file. Throws InputError("path: cannot open ...") when missing.
std::string read_file_bytes(const std::filesystem::path& path);

}  // namespace dirtflow::stages
