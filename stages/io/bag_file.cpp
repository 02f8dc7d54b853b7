#include "io/bag_file.h"

#include "io/input_error.h"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstring>
#include <utility>

namespace dirtflow::stages {
namespace fs = std::filesystem;

namespace {

constexpr std::uint8_t kOpMessageDefinition = 0x01;  // format 1.2, skipped inside chunks
constexpr std::uint8_t kOpMessageData = 0x02;
constexpr std::uint8_t kOpFileHeader = 0x03;
constexpr std::uint8_t kOpIndexData = 0x04;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;
constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr std::size_t kVersionLineSize = sizeof(kVersionLine) - 1;

std::uint32_t load_u32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

// "name=value" fields of a record header, in order (a later duplicate wins, as in rosbag).
using Fields = std::vector<std::pair<std::string, std::string>>;

// Parses header bytes; returns "" or why they are not a header.
std::string parse_fields(const std::uint8_t* p, std::size_t n, Fields& out) {
  out.clear();
  std::size_t i = 0;
  while (i < n) {
    if (n - i < 4) return "a field length is cut off at the end of the header";
    const std::uint32_t len = load_u32(p + i);
    i += 4;
    if (len > n - i)
      return "a field of " + std::to_string(len) + " bytes runs past the end of the header (" +
             std::to_string(n - i) + " bytes left)";
    const auto* begin = reinterpret_cast<const char*>(p + i);
    const auto* eq = static_cast<const char*>(std::memchr(begin, '=', len));
    if (!eq) return "a field without '=' (" + std::to_string(len) + " bytes)";
    out.emplace_back(std::string(begin, eq), std::string(eq + 1, begin + len));
    i += len;
  }
  return {};
}

const std::string* find_field(const Fields& fields, const std::string& name) {
  for (auto it = fields.rbegin(); it != fields.rend(); ++it)
    if (it->first == name) return &it->second;
  return nullptr;
}

std::string at_byte(std::uint64_t pos) { return " at byte " + std::to_string(pos); }

}  // namespace

struct BagFile::Record {
  std::uint64_t pos = 0;  // of the header length
  Fields fields;
  std::uint64_t data_pos = 0;  // of the data
  std::uint32_t data_size = 0;
  std::uint64_t end = 0;  // first byte after the record
  std::string kind;       // "chunk record at byte N", for messages

  const std::string& field(const BagFile& bag, const char* name) const {
    const std::string* v = find_field(fields, name);
    if (!v) bag.fail(kind + " has no '" + name + "' field");
    return *v;
  }
  template <typename T>
  T number(const BagFile& bag, const char* name) const {
    const std::string& v = field(bag, name);
    if (v.size() != sizeof(T))
      bag.fail(kind + ": field '" + name + "' is " + std::to_string(v.size()) +
               " bytes, expected " + std::to_string(sizeof(T)));
    T out = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      out |= static_cast<T>(static_cast<unsigned char>(v[i])) << (8 * i);
    return out;
  }
  std::uint8_t op(const BagFile& bag) const { return number<std::uint8_t>(bag, "op"); }
  void expect_op(const BagFile& bag, std::uint8_t op_code) const {
    const std::uint8_t o = op(bag);
    if (o != op_code)
      bag.fail(kind + " has op " + std::to_string(o) + ", expected " + std::to_string(op_code));
  }
};

void BagFile::fail(const std::string& what) const {
  throw InputError(path_, "cannot read bag: " + what);
}

void BagFile::read_at(std::uint64_t pos, std::size_t n, void* out) {
  if (pos > file_size_ || n > file_size_ - pos)
    fail(std::to_string(n) + " bytes" + at_byte(pos) + " run past the end of the file (" +
         std::to_string(file_size_) + " bytes; truncated?)");
  file_.clear();
  file_.seekg(static_cast<std::streamoff>(pos));
  file_.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
  if (!file_) fail("read error" + at_byte(pos) + " (the file changed while it was read?)");
}

BagFile::Record BagFile::record_at(std::uint64_t pos, const char* kind) {
  Record r;
  r.pos = pos;
  r.kind = std::string(kind) + " record" + at_byte(pos);
  std::uint8_t len[4];
  if (pos > file_size_ || file_size_ - pos < 4)
    fail(r.kind + ": the file ends there (" + std::to_string(file_size_) + " bytes; truncated?)");
  read_at(pos, 4, len);
  const std::uint32_t header_size = load_u32(len);
  const std::uint64_t left = file_size_ - pos - 4;
  if (header_size > kMaxBagRecordHeaderBytes || header_size > left)
    fail(r.kind + ": a header of " + std::to_string(header_size) + " bytes " +
         (header_size > left
              ? "runs past the end of the file (" + std::to_string(left) + " bytes left)"
              : "is more than the " + std::to_string(kMaxBagRecordHeaderBytes) +
                    " bytes any header needs"));
  std::vector<std::uint8_t> header(header_size);
  read_at(pos + 4, header_size, header.data());
  if (const std::string why = parse_fields(header.data(), header.size(), r.fields); !why.empty())
    fail(r.kind + ": " + why);
  const std::uint64_t size_pos = pos + 4 + header_size;
  if (file_size_ - size_pos < 4)
    fail(r.kind + ": the file ends before its data length (truncated?)");
  read_at(size_pos, 4, len);
  r.data_size = load_u32(len);
  r.data_pos = size_pos + 4;
  if (r.data_size > file_size_ - r.data_pos)
    fail(r.kind + ": data of " + std::to_string(r.data_size) +
         " bytes runs past the end of the file (" + std::to_string(file_size_ - r.data_pos) +
         " bytes left; truncated?)");
  r.end = r.data_pos + r.data_size;
  return r;
}

BagFile::BagFile(const fs::path& path) : path_(path) {
  file_.open(path, std::ios::binary);
  if (!file_) fail("cannot open the file");
  file_.seekg(0, std::ios::end);
  const std::streamoff end = file_.tellg();
  if (end < 0) fail("cannot tell the file's size");
  file_size_ = static_cast<std::uint64_t>(end);

  // Version line.
  char version[kVersionLineSize] = {};
  const std::size_t have =
      static_cast<std::size_t>(std::min<std::uint64_t>(file_size_, kVersionLineSize));
  read_at(0, have, version);
  const std::string line(version, have);
  if (line != kVersionLine) {
    if (line.rfind("#ROSBAG V", 0) == 0) {
      const std::string v = line.substr(
          9, line.find('\n') == std::string::npos ? std::string::npos : line.find('\n') - 9);
      fail("bag format version '" + v + "' is not supported (only 2.0)");
    }
    fail("not a bag: the file does not start with '#ROSBAG V2.0'");
  }

  // File header: where the index is and how much of it there is.
  const Record header = record_at(kVersionLineSize, "file header");
  header.expect_op(*this, kOpFileHeader);
  const auto index_pos = header.number<std::uint64_t>(*this, "index_pos");
  const auto connection_count = header.number<std::uint32_t>(*this, "conn_count");
  const auto chunk_count = header.number<std::uint32_t>(*this, "chunk_count");
  if (index_pos == 0)
    fail("the bag has no index (its recording did not finish; 'rosbag reindex' rebuilds it)");
  if (index_pos < header.end || index_pos >= file_size_)
    fail("the file header's index position " + std::to_string(index_pos) +
         " lies outside the file's records (bytes " + std::to_string(header.end) + " to " +
         std::to_string(file_size_) + "; truncated?)");

  // Index section: connections, then one chunk info per chunk.
  std::uint64_t pos = index_pos;
  Fields connection_header;
  for (std::uint32_t i = 0; i < connection_count; ++i) {
    const Record r = record_at(pos, "connection");
    r.expect_op(*this, kOpConnection);
    BagConnection c;
    c.id = r.number<std::uint32_t>(*this, "conn");
    c.topic = r.field(*this, "topic");
    if (r.data_size > kMaxBagRecordHeaderBytes)
      fail(r.kind + ": a connection header of " + std::to_string(r.data_size) +
           " bytes is more than " + std::to_string(kMaxBagRecordHeaderBytes));
    std::vector<std::uint8_t> data(r.data_size);
    read_at(r.data_pos, data.size(), data.data());
    if (const std::string why = parse_fields(data.data(), data.size(), connection_header);
        !why.empty())
      fail(r.kind + ": connection header: " + why);
    if (const std::string* t = find_field(connection_header, "type")) c.datatype = *t;
    if (const std::string* m = find_field(connection_header, "md5sum")) c.md5sum = *m;
    if (connection_by_id_.emplace(c.id, connections_.size()).second)
      connections_.push_back(std::move(c));
    pos = r.end;
  }
  struct ChunkInfo {
    std::uint64_t pos;
    std::uint32_t connections;
  };
  std::vector<ChunkInfo> infos;
  for (std::uint32_t i = 0; i < chunk_count; ++i) {
    const Record r = record_at(pos, "chunk info");
    r.expect_op(*this, kOpChunkInfo);
    if (const auto ver = r.number<std::uint32_t>(*this, "ver"); ver != 1)
      fail(r.kind + ": version " + std::to_string(ver) + ", expected 1");
    const auto chunk_pos = r.number<std::uint64_t>(*this, "chunk_pos");
    const auto count = r.number<std::uint32_t>(*this, "count");
    if (r.data_size != std::uint64_t{count} * 8)
      fail(r.kind + ": " + std::to_string(count) + " connections need " +
           std::to_string(std::uint64_t{count} * 8) + " bytes of data, it has " +
           std::to_string(r.data_size));
    infos.push_back({chunk_pos, count});
    pos = r.end;
  }

  // Chunks, each followed by one index record per connection in it. Chunks come in file order and
  // do not overlap, so that opening reads each byte of the file at most once.
  std::uint64_t previous_end = header.end;
  for (const ChunkInfo& info : infos) {
    if (info.pos < previous_end)
      fail("chunk" + at_byte(info.pos) + " overlaps the records before it (which end at byte " +
           std::to_string(previous_end) + ")");
    const Record r = record_at(info.pos, "chunk");
    r.expect_op(*this, kOpChunk);
    Chunk chunk;
    chunk.compression = r.field(*this, "compression");
    chunk.size = r.number<std::uint32_t>(*this, "size");
    chunk.data_pos = r.data_pos;
    chunk.data_size = r.data_size;
    if (chunk.compression != "none" && chunk.compression != "bz2" && chunk.compression != "lz4")
      fail(r.kind + ": unknown compression '" + chunk.compression + "' (none, bz2 or lz4)");
    if (chunk.size > kMaxBagChunkBytes)
      fail(r.kind + ": " + std::to_string(chunk.size) + " bytes uncompressed is more than " +
           std::to_string(kMaxBagChunkBytes));
    if (chunk.compression == "none" && chunk.size != chunk.data_size)
      fail(r.kind + ": an uncompressed chunk of " + std::to_string(chunk.size) + " bytes holds " +
           std::to_string(chunk.data_size));
    std::uint64_t at = r.end;
    for (std::uint32_t i = 0; i < info.connections; ++i) {
      const Record x = record_at(at, "index");
      x.expect_op(*this, kOpIndexData);
      if (const auto ver = x.number<std::uint32_t>(*this, "ver"); ver != 1)
        fail(x.kind + ": version " + std::to_string(ver) + ", expected 1");
      const auto id = x.number<std::uint32_t>(*this, "conn");
      const auto count = x.number<std::uint32_t>(*this, "count");
      if (!connection_by_id_.count(id))
        fail(x.kind + ": connection " + std::to_string(id) + " is not declared in the bag's index");
      if (x.data_size != std::uint64_t{count} * 12)
        fail(x.kind + ": " + std::to_string(count) + " entries need " +
             std::to_string(std::uint64_t{count} * 12) + " bytes of data, it has " +
             std::to_string(x.data_size));
      std::vector<std::uint8_t> data(x.data_size);
      read_at(x.data_pos, data.size(), data.data());
      for (std::uint32_t k = 0; k < count; ++k) {
        const std::uint8_t* e = data.data() + 12 * std::size_t{k};
        BagIndexEntry entry;
        entry.time = {load_u32(e), load_u32(e + 4)};
        entry.connection = id;
        entry.chunk_pos = info.pos;
        entry.offset = load_u32(e + 8);
        if (entry.offset >= chunk.size)
          fail(x.kind + ": entry " + std::to_string(k) + " points to offset " +
               std::to_string(entry.offset) + " of a chunk of " + std::to_string(chunk.size) +
               " bytes");
        index_.push_back(entry);
      }
      at = x.end;
    }
    if (at > index_pos)
      fail("chunk" + at_byte(info.pos) + " and its index run into the bag's index section (byte " +
           std::to_string(index_pos) + ")");
    previous_end = at;
    chunks_.emplace(info.pos, std::move(chunk));
  }
}

BagFile::~BagFile() = default;

const BagConnection& BagFile::connection(std::uint32_t id) const {
  return connections_.at(connection_by_id_.at(id));
}

std::vector<BagIndexEntry> BagFile::entries(
    const std::function<bool(const BagConnection&)>& wanted) const {
  std::vector<BagIndexEntry> out;
  for (const BagIndexEntry& e : index_)
    if (wanted(connection(e.connection))) out.push_back(e);
  std::stable_sort(out.begin(), out.end(), [](const BagIndexEntry& a, const BagIndexEntry& b) {
    return a.time.nanoseconds() < b.time.nanoseconds();
  });
  return out;
}

void BagFile::load_chunk(std::uint64_t chunk_pos) {
  if (loaded_chunk_ == chunk_pos) return;
  const Chunk& c = chunks_.at(chunk_pos);
  const std::string where = "chunk" + at_byte(chunk_pos);
  loaded_chunk_ = 0;
  // Not value-initialised: a large chunk costs only the pages its data fills.
  chunk_data_.reset(new std::uint8_t[std::max<std::size_t>(c.size, 1)]);
  chunk_size_ = c.size;
  if (c.compression == "none") {
    read_at(c.data_pos, c.size, chunk_data_.get());
  } else {
    compressed_.resize(c.data_size);
    read_at(c.data_pos, c.data_size, compressed_.data());
    unsigned int produced = c.size;
    bool ok;
    std::string error;
    if (c.compression == "bz2") {
      const int rc = BZ2_bzBuffToBuffDecompress(
          reinterpret_cast<char*>(chunk_data_.get()), &produced,
          reinterpret_cast<char*>(compressed_.data()), c.data_size, 0, 0);
      ok = rc == BZ_OK;
      if (!ok)
        error = rc == BZ_OUTBUFF_FULL ? "it decompresses to more than the " +
                                            std::to_string(c.size) + " bytes its header declares"
                                      : "bz2 data error " + std::to_string(rc);
    } else {
      const int rc =
          roslz4_buffToBuffDecompress(reinterpret_cast<char*>(compressed_.data()), c.data_size,
                                      reinterpret_cast<char*>(chunk_data_.get()), &produced);
      ok = rc == ROSLZ4_OK;
      if (!ok)
        error = rc == ROSLZ4_OUTPUT_SMALL
                    ? "it decompresses to more than the " + std::to_string(c.size) +
                          " bytes its header declares"
                    : "lz4 data error " + std::to_string(rc);
    }
    if (!ok) fail(where + ": " + error);
    if (produced != c.size)
      fail(where + ": it decompresses to " + std::to_string(produced) +
           " bytes, its header declares " + std::to_string(c.size));
  }
  loaded_chunk_ = chunk_pos;
}

BagBytes BagFile::message(const BagIndexEntry& entry) {
  load_chunk(entry.chunk_pos);
  const std::uint8_t* d = chunk_data_.get();
  const std::size_t n = chunk_size_;
  const std::string where = "chunk" + at_byte(entry.chunk_pos);
  // Connection (and old message definition) records may precede the message (rosbag's rule).
  std::size_t off = entry.offset;
  Fields fields;
  for (;;) {
    const std::string at = where + ", offset " + std::to_string(off) + ": ";
    if (n - off < 4) fail(at + "a record header length is cut off by the end of the chunk");
    const std::uint32_t header_size = load_u32(d + off);
    if (header_size > n - off - 4)
      fail(at + "a header of " + std::to_string(header_size) +
           " bytes runs past the end of the chunk");
    if (const std::string why = parse_fields(d + off + 4, header_size, fields); !why.empty())
      fail(at + why);
    const std::size_t size_at = off + 4 + header_size;
    if (n - size_at < 4) fail(at + "the record's data length is cut off by the end of the chunk");
    const std::uint32_t data_size = load_u32(d + size_at);
    if (data_size > n - size_at - 4)
      fail(at + "data of " + std::to_string(data_size) + " bytes runs past the end of the chunk");
    const std::string* op = find_field(fields, "op");
    if (!op || op->size() != 1) fail(at + "a record without a 1-byte 'op' field");
    const auto code = static_cast<std::uint8_t>((*op)[0]);
    if (code == kOpMessageData) return {d + size_at + 4, data_size};
    if (code != kOpConnection && code != kOpMessageDefinition)
      fail(at + "expected a message record, found op " + std::to_string(code));
    off = size_at + 4 + data_size;
    if (off >= n) fail(at + "no message record follows before the end of the chunk");
  }
}

}  // namespace dirtflow::stages
