// ROS 1 bag files (format 2.0, docs/formats.md section 2) read as a container: the
// connections, the index of every message (time, chunk, offset) and each message's serialized
// bytes. BagReader (bag.h) reads through it; BagWriter writes with rosbag_storage.
//
// Every length, count and offset in the file is checked against the file and against the record
// that holds it before it is used, so a damaged or hostile bag is an InputError "bag: cannot read
// bag: <what is wrong, and at which byte>", never a read out of bounds or an allocation of a
// made-up size. (rosbag_storage's reader trusts them: a record whose header claims 4 GiB gets a
// 4 GiB buffer, an index offset past its chunk is read past the chunk, an index entry of an
// undeclared connection dereferences a null pointer.) What is checked when the bag opens:
//   - the "#ROSBAG V2.0" line (other versions are refused), the file header record, its index
//     position inside the file;
//   - every record's header and data lie inside the file; headers are at most
//     kMaxBagRecordHeaderBytes; every field the format requires is there, of its size;
//   - connection records, chunk info records (each chunk once, in file order, chunks not
//     overlapping), chunk headers (compression none, bz2 or lz4; at most kMaxBagChunkBytes
//     uncompressed; an uncompressed chunk's data is its size), index records (of declared
//     connections, their data exactly count x 12 bytes, every offset inside its chunk).
// When a message is read: its chunk decompresses to exactly the size its header declares, and the
// records from the offset to the message lie inside the chunk.
//
// C++17 (the ROS translation unit includes it); no ROS header.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace dirtflow::stages {

/// Longest record header (and connection header) read, bytes: a connection's message definition
/// is a few kilobytes, every other header tens of bytes.
inline constexpr std::uint32_t kMaxBagRecordHeaderBytes = 16u << 20;
/// Largest chunk, uncompressed (bytes): rosbag closes a chunk past 768 kB, so a chunk is that plus
/// its last message (a 640 x 480 cloud is 9.8 MB).
inline constexpr std::uint64_t kMaxBagChunkBytes = std::uint64_t{1} << 30;

struct BagConnection {
  std::uint32_t id = 0;
  std::string topic;
  std::string datatype;  ///< "sensor_msgs/PointCloud2"
  std::string md5sum;
};

/// Bag time of a message (ros::Time's sec and nsec).
struct BagTime {
  std::uint32_t sec = 0, nsec = 0;
  double seconds() const { return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec); }
  std::uint64_t nanoseconds() const { return std::uint64_t{sec} * 1000000000u + nsec; }
};

struct BagIndexEntry {
  BagTime time;
  std::uint32_t connection = 0;
  std::uint64_t chunk_pos = 0;  ///< byte of the chunk record in the file
  std::uint32_t offset = 0;     ///< of the message's records in the uncompressed chunk
};

/// A message's serialized bytes (valid until the next BagFile::message call).
struct BagBytes {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

class BagFile {
 public:
  /// Opens and checks the bag's structure and index (see above). Throws InputError.
  explicit BagFile(const std::filesystem::path& path);
  ~BagFile();
  BagFile(const BagFile&) = delete;
  BagFile& operator=(const BagFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// Every declared connection, in file order.
  const std::vector<BagConnection>& connections() const { return connections_; }
  /// The connection with this id (every index entry's connection exists).
  const BagConnection& connection(std::uint32_t id) const;
  /// The index entries of the connections `wanted` accepts, by time; equal times in file order.
  std::vector<BagIndexEntry> entries(const std::function<bool(const BagConnection&)>& wanted) const;
  /// The serialized message an entry points to; decompresses its chunk unless it is the chunk of
  /// the previous call. Throws InputError.
  BagBytes message(const BagIndexEntry& entry);

 private:
  struct Record;
  struct Chunk {
    std::uint64_t data_pos = 0;
    std::uint32_t data_size = 0;  ///< as stored
    std::uint32_t size = 0;       ///< uncompressed
    std::string compression;
  };
  [[noreturn]] void fail(const std::string& what) const;
  Record record_at(std::uint64_t pos, const char* kind);
  void read_at(std::uint64_t pos, std::size_t n, void* out);
  void load_chunk(std::uint64_t chunk_pos);

  std::filesystem::path path_;
  std::ifstream file_;
  std::uint64_t file_size_ = 0;
  std::vector<BagConnection> connections_;
  std::map<std::uint32_t, std::size_t> connection_by_id_;
  std::map<std::uint64_t, Chunk> chunks_;
  std::vector<BagIndexEntry> index_;  // file order
  std::uint64_t loaded_chunk_ = 0;    // 0: none (no chunk starts at byte 0)
  std::unique_ptr<std::uint8_t[]> chunk_data_;
  std::size_t chunk_size_ = 0;
  std::vector<std::uint8_t> compressed_;
};

}  // namespace dirtflow::stages
