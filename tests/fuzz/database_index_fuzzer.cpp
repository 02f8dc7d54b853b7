// Fuzz target: the 2012 IPA database index (dirt_database.txt). Read twice: as a list alone
// (entries need not exist) and as dirtflow run reads it (each entry's bag or folder must exist).
// Bad input must give an InputError naming the file and line.
#include "fuzz_support.h"

#include "io/database_index.h"
#include "io/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dirtflow::stages;
  const auto index = dirtflow::fuzz::write_input("dirt_database.txt", data, size);
  for (const bool require_existing : {false, true}) {
    try {
      const auto entries = read_database_index(index, {require_existing});
      for (const IndexEntry& e : entries) grid_for_index_entry(e);
      dirtflow::fuzz::note_read(std::to_string(entries.size()) + " scenes");
    } catch (const InputError& e) {
      dirtflow::fuzz::note_refused(e);
    }
  }
  return 0;
}
