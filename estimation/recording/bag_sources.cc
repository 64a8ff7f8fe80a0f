#include "estimation/recording/bag_sources.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <bzlib.h>
#include <lz4frame.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <roslz4/lz4s.h>
#include <ros/serialization.h>
#include <sqlite3.h>
#include <zstd.h>

#include "estimation/detection/folder_import.h"
#include "estimation/io/input_guard.h"

namespace activecal {
namespace {

constexpr uint64_t kMaxRecordBytes = 1ull << 30;  // a chunk or message over 1 GiB is refused

// A message's serialized bytes.
std::vector<uint8_t> Serialized(const rosbag::MessageInstance& m) {
  std::vector<uint8_t> bytes(m.size());
  ros::serialization::OStream stream(bytes.data(), static_cast<uint32_t>(bytes.size()));
  m.write(stream);
  return bytes;
}

// One record of a bag (header fields, then data) at `at`: its fields and
// where its data lies, every length checked against the file.
struct BagRecord {
  std::map<std::string, std::string> fields;
  uint64_t data_at = 0;
  uint32_t data_len = 0;
};

bool ReadRecord(std::istream* in, uint64_t at, uint64_t end, BagRecord* r) {
  uint32_t header_len = 0;
  if (at + 8 > end) return false;
  in->seekg(static_cast<std::streamoff>(at));
  in->read(reinterpret_cast<char*>(&header_len), 4);
  if (!*in || header_len > 1u << 20 || at + 8 + header_len > end) return false;
  std::string header(header_len, '\0');
  in->read(header.data(), header_len);
  uint32_t data_len = 0;
  in->read(reinterpret_cast<char*>(&data_len), 4);
  if (!*in || at + 8 + header_len + data_len > end) return false;
  r->fields.clear();
  for (size_t i = 0; i + 4 <= header.size();) {
    uint32_t len = 0;
    std::memcpy(&len, header.data() + i, 4);
    i += 4;
    if (len > header.size() - i) return false;
    const std::string field = header.substr(i, len);
    i += len;
    const size_t eq = field.find('=');
    if (eq != std::string::npos) r->fields[field.substr(0, eq)] = field.substr(eq + 1);
  }
  r->data_at = at + 8 + header_len;
  r->data_len = data_len;
  return true;
}

// The index's connection and chunk-info records, each chunk's header and
// records, and the index records after each chunk, checked before rosbag
// reads them. rosbag (librosbag-storage 1.15) trusts a bag's lengths and
// offsets: it allocates a chunk's claimed uncompressed size before
// decompressing, and reads a message at whatever offset an index entry
// names (a damaged entry is a segmentation fault inside the library, found
// by tests/fuzz/bag_reader_fuzzer.cc). So every chunk is decompressed once
// here (libbz2, Debian's roslz4) and its records walked; each index entry
// must name the start of a message record of its chunk. This is the
// reading rosbag does, repeated with the checks it lacks; the container's
// reading itself stays rosbag's.
Status CheckChunks(const std::string& path, std::istream* in, uint64_t file_size, uint64_t index_pos,
                   uint32_t conn_count, uint32_t chunk_count) {
  constexpr uint32_t kMaxChunkBytes = 1u << 30;
  auto damaged = [&path](const std::string& what) { return Status::Error(path + ": damaged ROS bag: " + what); };
  uint64_t at = index_pos;
  BagRecord r;
  for (uint32_t i = 0; i < conn_count; ++i) {
    if (!ReadRecord(in, at, file_size, &r) || r.fields["op"] != std::string(1, '\x07'))
      return damaged("connection record " + std::to_string(i) + " of its index does not read");
    at = r.data_at + r.data_len;
  }
  std::vector<uint64_t> chunks;
  for (uint32_t i = 0; i < chunk_count; ++i) {
    if (!ReadRecord(in, at, file_size, &r) || r.fields["op"] != std::string(1, '\x06') ||
        r.fields["chunk_pos"].size() != 8)
      return damaged("chunk record " + std::to_string(i) + " of its index does not read");
    uint64_t chunk_pos = 0;
    std::memcpy(&chunk_pos, r.fields["chunk_pos"].data(), 8);
    chunks.push_back(chunk_pos);
    at = r.data_at + r.data_len;
  }
  std::set<uint32_t> connections;
  {
    // The connection ids the index declares.
    uint64_t c_at = index_pos;
    for (uint32_t i = 0; i < conn_count; ++i) {
      ReadRecord(in, c_at, file_size, &r);
      if (r.fields["conn"].size() != 4) return damaged("connection record " + std::to_string(i) + " has no id");
      uint32_t id = 0;
      std::memcpy(&id, r.fields["conn"].data(), 4);
      connections.insert(id);
      c_at = r.data_at + r.data_len;
    }
  }
  std::vector<char> packed, chunk;
  for (size_t i = 0; i < chunks.size(); ++i) {
    const std::string which = "chunk " + std::to_string(i) + " (at byte " + std::to_string(chunks[i]) + ")";
    if (chunks[i] < 13 || !ReadRecord(in, chunks[i], index_pos, &r) || r.fields["op"] != std::string(1, '\x05') ||
        r.fields["size"].size() != 4)
      return damaged(which + " does not read before the index");
    uint32_t size = 0;
    std::memcpy(&size, r.fields["size"].data(), 4);
    const std::string compression = r.fields["compression"];
    if (compression != "none" && compression != "bz2" && compression != "lz4")
      return damaged(which + ": unknown compression '" + compression + "'");
    if ((compression == "none" && size != r.data_len) || size > kMaxChunkBytes) {
      return damaged(which + " claims " + std::to_string(size) + " bytes uncompressed from " +
                     std::to_string(r.data_len) + " (" + compression + ")");
    }
    // The chunk as rosbag will see it: its records must tile it.
    packed.resize(r.data_len);
    in->seekg(static_cast<std::streamoff>(r.data_at));
    in->read(packed.data(), r.data_len);
    if (!*in) return damaged(which + " is cut");
    const uint64_t after_chunk = r.data_at + r.data_len;
    if (compression == "none") {
      chunk.swap(packed);
    } else {
      chunk.assign(size, '\0');
      unsigned int out_size = size;
      int ok = 0;
      if (compression == "bz2") {
        ok = BZ2_bzBuffToBuffDecompress(chunk.data(), &out_size, packed.data(), r.data_len, 0, 0) == BZ_OK;
      } else {
        ok = roslz4_buffToBuffDecompress(packed.data(), r.data_len, chunk.data(), &out_size) == ROSLZ4_OK;
      }
      if (!ok || out_size != size) return damaged(which + " does not decompress (" + compression + ") to its size");
    }
    std::set<uint32_t> messages;  // offsets of its message records
    for (uint64_t off = 0; off < chunk.size();) {
      if (off + 4 > chunk.size()) return damaged(which + ": a record is cut at its end");
      uint32_t header_len = 0, data_len = 0;
      std::memcpy(&header_len, chunk.data() + off, 4);
      if (off + 8 + static_cast<uint64_t>(header_len) > chunk.size()) return damaged(which + ": a record overruns it");
      std::memcpy(&data_len, chunk.data() + off + 4 + header_len, 4);
      const uint64_t next = off + 8 + static_cast<uint64_t>(header_len) + data_len;
      if (next > chunk.size()) return damaged(which + ": a record's data overruns it");
      // The header's fields must tile it too; the op is one of a chunk's.
      std::string op;
      for (uint64_t f = off + 4; f < off + 4 + header_len;) {
        if (f + 4 > off + 4 + header_len) return damaged(which + ": a record's header is cut");
        uint32_t len = 0;
        std::memcpy(&len, chunk.data() + f, 4);
        f += 4;
        if (len > off + 4 + header_len - f) return damaged(which + ": a record's header field overruns it");
        if (len == 4 && std::memcmp(chunk.data() + f, "op=", 3) == 0) op = std::string(1, chunk[f + 3]);
        f += len;
      }
      if (op == std::string(1, '\x02')) {
        messages.insert(static_cast<uint32_t>(off));
      } else if (op != std::string(1, '\x07')) {
        return damaged(which + ": holds a record that is neither a message nor a connection");
      }
      off = next;
    }
    // Its index records: every entry a message record of the chunk, of a
    // declared connection.
    uint64_t index_at = after_chunk;
    BagRecord ix;
    while (index_at < index_pos && ReadRecord(in, index_at, index_pos, &ix) &&
           ix.fields["op"] == std::string(1, '\x04')) {
      uint32_t conn = 0, count = 0;
      if (ix.fields["conn"].size() != 4 || ix.fields["count"].size() != 4)
        return damaged(which + ": an index record lacks its connection or count");
      std::memcpy(&conn, ix.fields["conn"].data(), 4);
      std::memcpy(&count, ix.fields["count"].data(), 4);
      if (!connections.count(conn)) return damaged(which + ": an index record names an unknown connection");
      if (static_cast<uint64_t>(count) * 12 != ix.data_len)
        return damaged(which + ": an index record's count does not match its entries");
      std::vector<char> entries(ix.data_len);
      in->seekg(static_cast<std::streamoff>(ix.data_at));
      in->read(entries.data(), ix.data_len);
      if (!*in) return damaged(which + ": an index record is cut");
      for (uint32_t e = 0; e < count; ++e) {
        uint32_t offset = 0;
        std::memcpy(&offset, entries.data() + 12 * e + 8, 4);
        if (!messages.count(offset)) return damaged(which + ": an index entry points at no message of the chunk");
      }
      index_at = ix.data_at + ix.data_len;
    }
  }
  return Status::Ok();
}

// The bag's first record, checked before rosbag opens it: its version line
// and the header's claims (where the index lies, how many connections and
// chunks) against the file's size, so that a file that is not a bag, a
// ROS 2 bag, a truncated or unindexed bag and an index claiming more than
// the file holds each get their own message.
Status CheckBagHeader(const std::string& path) {
  // A regular file (not a FIFO or a device) within the bag limit; then read
  // in place by offsets, never whole (estimation/io/input_guard.h).
  const auto checked = CheckInputFile(path, InputKind::kBag);
  if (!checked.ok()) return Status::Error(path + ": " + checked.message());
  const uint64_t file_size = *checked;
  // guard-exempt: the bag passed CheckInputFile(kBag) above; its records are read by offset, bounded by its size
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open");
  char magic[13] = {0};
  in.read(magic, sizeof(magic));
  const std::string line(magic, static_cast<size_t>(in.gcount()));
  if (line != "#ROSBAG V2.0\n") {
    if (line.rfind("#ROSBAG V", 0) == 0)
      return Status::Error(path + ": ROS bag version " + line.substr(9, 3) + ": only version 2.0 is read (`rosbag fix`)");
    return Status::Error(path + ": not a ROS 1 bag (no #ROSBAG V2.0 line), a ROS 2 .db3 or an MCAP file");
  }
  // The bag header record: header_len, fields (len, name=value), data_len.
  uint32_t header_len = 0;
  in.read(reinterpret_cast<char*>(&header_len), 4);
  if (!in || header_len > 4096 || 17u + header_len > file_size)
    return Status::Error(path + ": truncated or damaged ROS bag (its header record does not read)");
  std::string header(header_len, '\0');
  in.read(header.data(), header_len);
  if (!in) return Status::Error(path + ": truncated ROS bag (its header record is cut)");
  uint64_t index_pos = 0;
  uint32_t conn_count = 0, chunk_count = 0;
  bool have_index = false;
  for (size_t at = 0; at + 4 <= header.size();) {
    uint32_t len = 0;
    std::memcpy(&len, header.data() + at, 4);
    at += 4;
    if (len > header.size() - at) return Status::Error(path + ": damaged ROS bag (a header field overruns its record)");
    const std::string field = header.substr(at, len);
    at += len;
    const size_t eq = field.find('=');
    if (eq == std::string::npos) continue;
    const std::string name = field.substr(0, eq), value = field.substr(eq + 1);
    if (name == "index_pos" && value.size() == 8) {
      std::memcpy(&index_pos, value.data(), 8);
      have_index = true;
    } else if (name == "conn_count" && value.size() == 4) {
      std::memcpy(&conn_count, value.data(), 4);
    } else if (name == "chunk_count" && value.size() == 4) {
      std::memcpy(&chunk_count, value.data(), 4);
    }
  }
  if (!have_index) return Status::Error(path + ": damaged ROS bag (its header has no index position)");
  if (index_pos == 0)
    return Status::Error(path + ": the bag has no index (the recording was not closed): `rosbag reindex` it first");
  if (index_pos >= file_size) {
    return Status::Error(path + ": truncated ROS bag: its index is said to start at byte " +
                         std::to_string(index_pos) + " of a " + std::to_string(file_size) +
                         "-byte file (`rosbag reindex` may recover it)");
  }
  // Each connection and chunk record takes tens of bytes at least.
  const uint64_t records_room = (file_size - index_pos) / 16 + 1;
  if (conn_count > records_room || chunk_count > records_room) {
    return Status::Error(path + ": damaged ROS bag: its header claims " + std::to_string(conn_count) +
                         " connections and " + std::to_string(chunk_count) + " chunks, more than its index's " +
                         std::to_string(file_size - index_pos) + " bytes hold");
  }
  return CheckChunks(path, &in, file_size, index_pos, conn_count, chunk_count);
}


// --- ROS 1: rosbag, after the checks above.
class Ros1Source : public MessageSource {
 public:
  static StatusOr<std::unique_ptr<MessageSource>> Open(const std::string& path) {
    if (Status s = CheckBagHeader(path); !s.ok()) return s;
    auto source = std::make_unique<Ros1Source>();
    source->bag_.open(path, rosbag::bagmode::Read);
    rosbag::View all(source->bag_);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) source->topics_.emplace(c->topic, c->datatype);
    return std::unique_ptr<MessageSource>(std::move(source));
  }
  std::string format() const override { return "ROS 1 bag V2.0"; }
  const std::map<std::string, std::string>& topics() const override { return topics_; }
  Status ForEach(const std::set<std::string>& topics,
                 const std::function<Status(const SourceMessage&)>& each) override {
    rosbag::View view(bag_, rosbag::TopicQuery(std::vector<std::string>(topics.begin(), topics.end())));
    for (const rosbag::MessageInstance& m : view) {
      SourceMessage message;
      message.topic = m.getTopic();
      message.time_s = m.getTime().toSec();
      message.cdr = false;
      message.bytes = [m]() { return Serialized(m); };
      if (Status s = each(message); !s.ok()) return s;
    }
    return Status::Ok();
  }

 private:
  rosbag::Bag bag_;
  std::map<std::string, std::string> topics_;
};

// --- ROS 2 .db3: SQLite.
class Db3Source : public MessageSource {
 public:
  static StatusOr<std::unique_ptr<MessageSource>> Open(const std::string& path) {
    auto source = std::make_unique<Db3Source>();
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.size() > 4 && name.substr(name.size() - 4) == ".db3") source->files_.push_back(entry.path().string());
        if (name.size() > 9 && name.substr(name.size() - 9) == ".db3.zstd")
          return Status::Error(path + ": its .db3 files are zstd-compressed (`ros2 bag decompress` them first)");
      }
      std::sort(source->files_.begin(), source->files_.end(), NaturalLess);
      if (source->files_.empty()) return Status::Error(path + ": a folder with no .db3 file (not a rosbag2 SQLite bag)");
    } else {
      source->files_.push_back(path);
    }
    for (const std::string& file : source->files_) {
      if (auto checked = CheckInputFile(file, InputKind::kBag); !checked.ok())
        return Status::Error(file + ": " + checked.message());
      auto db = Database::Open(file);
      if (!db.ok()) return db.status();
      auto topics = (*db)->Topics();
      if (!topics.ok()) return topics.status();
      for (const auto& [id, topic] : *topics) source->topics_.emplace(topic.first, topic.second);
    }
    return std::unique_ptr<MessageSource>(std::move(source));
  }
  std::string format() const override { return "ROS 2 bag (SQLite .db3)"; }
  const std::map<std::string, std::string>& topics() const override { return topics_; }
  Status ForEach(const std::set<std::string>& topics,
                 const std::function<Status(const SourceMessage&)>& each) override {
    for (const std::string& file : files_) {
      auto db = Database::Open(file);
      if (!db.ok()) return db.status();
      auto ids = (*db)->Topics();
      if (!ids.ok()) return ids.status();
      databases_.push_back(std::move(*db));
      sqlite3* handle = databases_.back()->handle();
      sqlite3_stmt* statement = nullptr;
      if (sqlite3_prepare_v2(handle, "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp", -1,
                             &statement, nullptr) != SQLITE_OK) {
        return Status::Error(file + ": not a rosbag2 SQLite bag (" + sqlite3_errmsg(handle) + ")");
      }
      Status status = Status::Ok();
      int step = SQLITE_ROW;
      while ((step = sqlite3_step(statement)) == SQLITE_ROW) {
        const auto topic = ids->find(sqlite3_column_int64(statement, 0));
        if (topic == ids->end() || !topics.count(topic->second.first)) continue;
        const int size = sqlite3_column_bytes(statement, 2);
        const auto* data = static_cast<const uint8_t*>(sqlite3_column_blob(statement, 2));
        if (size < 0 || static_cast<uint64_t>(size) > kMaxRecordBytes || (size > 0 && data == nullptr)) {
          status = Status::Error(file + ": a message of " + topic->second.first + " does not read");
          break;
        }
        auto bytes = std::make_shared<std::vector<uint8_t>>(data, data + size);
        SourceMessage message;
        message.topic = topic->second.first;
        message.time_s = 1e-9 * static_cast<double>(sqlite3_column_int64(statement, 1));
        message.cdr = true;
        message.bytes = [bytes]() { return *bytes; };
        status = each(message);
        if (!status.ok()) break;
      }
      if (status.ok() && step != SQLITE_DONE)
        status = Status::Error(file + ": damaged SQLite bag (" + sqlite3_errmsg(handle) + ")");
      sqlite3_finalize(statement);
      if (!status.ok()) return status;
    }
    return Status::Ok();
  }

 private:
  class Database {
   public:
    static StatusOr<std::unique_ptr<Database>> Open(const std::string& file) {
      auto db = std::make_unique<Database>();
      if (sqlite3_open_v2(file.c_str(), &db->handle_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
        return Status::Error(file + ": cannot be opened as SQLite (" + sqlite3_errmsg(db->handle_) + ")");
      return db;
    }
    ~Database() { sqlite3_close(handle_); }
    sqlite3* handle() const { return handle_; }
    // id -> (name, type in ROS 1 spelling); CDR topics only.
    StatusOr<std::map<int64_t, std::pair<std::string, std::string>>> Topics() const {
      const std::string file = sqlite3_db_filename(handle_, "main") ? sqlite3_db_filename(handle_, "main") : "";
      sqlite3_stmt* statement = nullptr;
      if (sqlite3_prepare_v2(handle_, "SELECT id, name, type, serialization_format FROM topics", -1, &statement,
                             nullptr) != SQLITE_OK) {
        return Status::Error(file + ": not a rosbag2 SQLite bag (" + sqlite3_errmsg(handle_) + ")");
      }
      std::map<int64_t, std::pair<std::string, std::string>> topics;
      int step = SQLITE_ROW;
      while ((step = sqlite3_step(statement)) == SQLITE_ROW) {
        auto text = [statement](int column) {
          const unsigned char* t = sqlite3_column_text(statement, column);
          return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
        };
        const std::string format = text(3);
        if (format != "cdr") continue;  // only CDR messages are read; such a topic is as absent
        topics[sqlite3_column_int64(statement, 0)] = {text(1), Ros1TypeName(text(2))};
      }
      const bool done = step == SQLITE_DONE;
      sqlite3_finalize(statement);
      if (!done) return Status::Error(file + ": damaged SQLite bag (" + sqlite3_errmsg(handle_) + ")");
      return topics;
    }

   private:
    sqlite3* handle_ = nullptr;
  };
  std::vector<std::string> files_;
  std::map<std::string, std::string> topics_;
  std::vector<std::unique_ptr<Database>> databases_;  // kept while messages' bytes may be asked for
};

// --- MCAP.
class McapSource : public MessageSource {
 public:
  static StatusOr<std::unique_ptr<MessageSource>> Open(const std::string& path) {
    const auto checked = CheckInputFile(path, InputKind::kBag);
    if (!checked.ok()) return Status::Error(path + ": " + checked.message());
    auto source = std::make_unique<McapSource>();
    source->path_ = path;
    source->size_ = *checked;
    // guard-exempt: the file passed CheckInputFile(kBag) above; its records are read by offset, bounded by its size
    source->in_.open(path, std::ios::binary);
    if (!source->in_) return Status::Error(path + ": cannot open");
    // The channels: from the summary section when the footer names one
    // (writers repeat every schema and channel there), else from a first
    // pass over every record, chunks included.
    if (Status s = source->ReadSummary(); !s.ok()) return s;
    if (source->channels_.empty()) {
      if (Status s = source->Scan(nullptr, {}); !s.ok()) return s;
    }
    for (const auto& [id, channel] : source->channels_) source->topics_.emplace(channel.topic, channel.type);
    return std::unique_ptr<MessageSource>(std::move(source));
  }
  std::string format() const override { return "MCAP"; }
  const std::map<std::string, std::string>& topics() const override { return topics_; }
  Status ForEach(const std::set<std::string>& topics,
                 const std::function<Status(const SourceMessage&)>& each) override {
    return Scan(&each, topics);
  }

 private:
  struct Channel {
    std::string topic, type;
    bool cdr = true;
    bool readable = true;  // its encoding is CDR or ROS 1
  };
  // A little-endian view of bytes, every length checked.
  struct Bytes {
    const uint8_t* p;
    uint64_t n;
    uint64_t at = 0;
    template <typename T>
    bool Get(T* v) {
      if (sizeof(T) > n - at) return false;
      std::memcpy(v, p + at, sizeof(T));
      at += sizeof(T);
      return true;
    }
    bool String(std::string* s) {
      uint32_t len = 0;
      if (!Get(&len) || len > n - at) return false;
      s->assign(reinterpret_cast<const char*>(p + at), len);
      at += len;
      return true;
    }
    bool Skip32() {  // a uint32-prefixed byte array or map
      uint32_t len = 0;
      if (!Get(&len) || len > n - at) return false;
      at += len;
      return true;
    }
  };

  Status Damaged(const std::string& what) const { return Status::Error(path_ + ": damaged MCAP file: " + what); }

  // One record's content (op, bytes) from a chunk or the file.
  Status Record(uint8_t op, const uint8_t* data, uint64_t size, uint64_t where,
                const std::function<Status(const SourceMessage&)>* each, const std::set<std::string>& topics) {
    Bytes b{data, size};
    const std::string at = " (record at byte " + std::to_string(where) + ")";
    if (op == 0x03) {  // Schema
      uint16_t id = 0;
      std::string name, encoding;
      if (!b.Get(&id) || !b.String(&name) || !b.String(&encoding) || !b.Skip32()) return Damaged("a schema" + at);
      schemas_[id] = name;
    } else if (op == 0x04) {  // Channel
      uint16_t id = 0, schema = 0;
      std::string topic, encoding;
      if (!b.Get(&id) || !b.Get(&schema) || !b.String(&topic) || !b.String(&encoding) || !b.Skip32())
        return Damaged("a channel" + at);
      Channel c;
      c.topic = topic;
      c.type = schemas_.count(schema) ? Ros1TypeName(schemas_[schema]) : std::string("(no schema)");
      c.cdr = encoding == "cdr";
      c.readable = encoding == "cdr" || encoding == "ros1";
      channels_[id] = c;
    } else if (op == 0x05 && each != nullptr) {  // Message
      uint16_t channel = 0;
      uint32_t sequence = 0;
      uint64_t log_time = 0, publish_time = 0;
      if (!b.Get(&channel) || !b.Get(&sequence) || !b.Get(&log_time) || !b.Get(&publish_time))
        return Damaged("a message" + at);
      const auto c = channels_.find(channel);
      if (c == channels_.end()) return Damaged("a message of an unknown channel" + at);
      if (!topics.count(c->second.topic)) return Status::Ok();
      if (!c->second.readable)
        return Status::Error(path_ + ": topic " + c->second.topic + " is not CDR or ROS 1 encoded");
      auto bytes = std::make_shared<std::vector<uint8_t>>(data + b.at, data + size);
      SourceMessage message;
      message.topic = c->second.topic;
      message.time_s = 1e-9 * static_cast<double>(log_time);
      message.cdr = c->second.cdr;
      message.bytes = [bytes]() { return *bytes; };
      return (*each)(message);
    } else if (op == 0x06) {  // Chunk
      uint64_t start = 0, end = 0, uncompressed = 0, records = 0;
      uint32_t crc = 0;
      std::string compression;
      if (!b.Get(&start) || !b.Get(&end) || !b.Get(&uncompressed) || !b.Get(&crc) || !b.String(&compression) ||
          !b.Get(&records) || records > size - b.at)
        return Damaged("a chunk" + at);
      if (uncompressed > kMaxRecordBytes) return Damaged("a chunk claims " + std::to_string(uncompressed) + " bytes" + at);
      const uint8_t* packed = data + b.at;
      std::vector<uint8_t> plain;
      if (compression.empty()) {
        if (records != uncompressed) return Damaged("an uncompressed chunk's sizes differ" + at);
        plain.assign(packed, packed + records);
      } else if (compression == "zstd") {
        plain.resize(uncompressed);
        const size_t got = ZSTD_decompress(plain.data(), plain.size(), packed, records);
        if (ZSTD_isError(got) || got != uncompressed) return Damaged("a zstd chunk does not decompress" + at);
      } else if (compression == "lz4") {
        plain.resize(uncompressed);
        LZ4F_dctx* context = nullptr;
        if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) return Damaged("lz4" + at);
        size_t out_at = 0, in_at = 0, hint = 1;
        while (hint != 0 && in_at < records && out_at <= plain.size()) {
          size_t out_size = plain.size() - out_at, in_size = records - in_at;
          hint = LZ4F_decompress(context, plain.data() + out_at, &out_size, packed + in_at, &in_size, nullptr);
          if (LZ4F_isError(hint)) break;
          out_at += out_size;
          in_at += in_size;
          if (out_size == 0 && in_size == 0) break;
        }
        LZ4F_freeDecompressionContext(context);
        if (LZ4F_isError(hint) || hint != 0 || out_at != uncompressed)
          return Damaged("an lz4 chunk does not decompress to its size" + at);
      } else {
        return Status::Error(path_ + ": an MCAP chunk compressed with '" + compression + "' (zstd and lz4 are read)");
      }
      for (uint64_t off = 0; off < plain.size();) {
        uint8_t inner = 0;
        uint64_t len = 0;
        if (plain.size() - off < 9) return Damaged("a record is cut inside a chunk" + at);
        inner = plain[off];
        std::memcpy(&len, plain.data() + off + 1, 8);
        if (len > plain.size() - off - 9) return Damaged("a record overruns its chunk" + at);
        if (Status s = Record(inner, plain.data() + off + 9, len, where, each, topics); !s.ok()) return s;
        off += 9 + len;
      }
    }
    return Status::Ok();
  }

  // The summary section's schemas and channels (the footer: op 0x02, 20
  // bytes: summary_start, summary_offset_start, crc; then the magic).
  Status ReadSummary() {
    if (size_ < 8 + 29 + 8) return Status::Ok();
    uint8_t footer[29];
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(size_ - 8 - 29));
    in_.read(reinterpret_cast<char*>(footer), sizeof(footer));
    uint64_t len = 0, summary = 0;
    std::memcpy(&len, footer + 1, 8);
    std::memcpy(&summary, footer + 9, 8);
    if (!in_ || footer[0] != 0x02 || len != 20 || summary == 0) return Status::Ok();  // no summary: a full pass
    if (summary < 8 || summary > size_ - 8 - 29) return Damaged("its footer's summary start lies outside the file");
    std::vector<uint8_t> content;
    for (uint64_t at = summary; at < size_ - 8 - 29;) {
      uint8_t op = 0;
      uint64_t record = 0;
      in_.seekg(static_cast<std::streamoff>(at));
      in_.read(reinterpret_cast<char*>(&op), 1);
      in_.read(reinterpret_cast<char*>(&record), 8);
      if (!in_ || record > size_ - 8 - 29 - at - 9) return Damaged("a summary record overruns the summary");
      if (op == 0x03 || op == 0x04) {
        content.resize(record);
        in_.read(reinterpret_cast<char*>(content.data()), static_cast<std::streamsize>(record));
        if (!in_) return Damaged("a summary record is cut");
        if (Status s = Record(op, content.data(), record, at, nullptr, {}); !s.ok()) return s;
      }
      at += 9 + record;
    }
    return Status::Ok();
  }

  // Every record of the file from its start: schemas and channels always,
  // messages of `topics` to `each` when given.
  Status Scan(const std::function<Status(const SourceMessage&)>* each, const std::set<std::string>& topics) {
    char magic[8] = {0};
    in_.clear();
    in_.seekg(0);
    in_.read(magic, 8);
    if (!in_ || std::memcmp(magic, "\x89MCAP0\r\n", 8) != 0) return Status::Error(path_ + ": not an MCAP file");
    std::vector<uint8_t> content;
    for (uint64_t at = 8;;) {
      if (size_ - at < 9) return Status::Error(path_ + ": truncated MCAP file (it ends without its footer)");
      uint8_t op = 0;
      uint64_t len = 0;
      in_.seekg(static_cast<std::streamoff>(at));
      in_.read(reinterpret_cast<char*>(&op), 1);
      in_.read(reinterpret_cast<char*>(&len), 8);
      if (!in_) return Status::Error(path_ + ": truncated MCAP file");
      if (len > size_ - at - 9) {
        return Status::Error(path_ + ": truncated MCAP file: a record at byte " + std::to_string(at) + " claims " +
                             std::to_string(len) + " bytes, past the file's end");
      }
      if (op == 0x02 || op == 0x0F) return Status::Ok();  // Footer, DataEnd: the data section is over
      if (op == 0x03 || op == 0x04 || op == 0x05 || op == 0x06) {
        if (len > kMaxRecordBytes) return Damaged("a record of " + std::to_string(len) + " bytes at byte " + std::to_string(at));
        content.resize(len);
        in_.read(reinterpret_cast<char*>(content.data()), static_cast<std::streamsize>(len));
        if (!in_) return Status::Error(path_ + ": truncated MCAP file");
        if (Status s = Record(op, content.data(), len, at, each, topics); !s.ok()) return s;
      }
      at += 9 + len;
    }
  }

  std::string path_;
  uint64_t size_ = 0;
  // guard-exempt: opened in Open() only after CheckInputFile(kBag); read by offset, bounded by size_
  std::ifstream in_;
  std::map<uint16_t, std::string> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::map<std::string, std::string> topics_;
};

}  // namespace

std::string Ros1TypeName(const std::string& type) {
  const size_t msg = type.find("/msg/");
  if (msg == std::string::npos) return type;
  return type.substr(0, msg) + "/" + type.substr(msg + 5);
}

StatusOr<std::unique_ptr<MessageSource>> OpenMessageSource(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (std::filesystem::exists(std::filesystem::path(path) / "metadata.yaml", ec)) {
      // A rosbag2 folder: its storage by its files.
      for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.size() > 5 && name.substr(name.size() - 5) == ".mcap") return McapSource::Open(entry.path().string());
      }
      return Db3Source::Open(path);
    }
    return Status::Error(path + ": is a folder, not a file (nor a rosbag2 bag folder with metadata.yaml)");
  }
  const auto checked = CheckInputFile(path, InputKind::kBag);
  if (!checked.ok()) return Status::Error(path + ": " + checked.message());
  char magic[16] = {0};
  {
    // guard-exempt: the file passed CheckInputFile(kBag) above; only its first bytes are read here
    std::ifstream in(path, std::ios::binary);
    in.read(magic, sizeof(magic));
  }
  if (std::memcmp(magic, "SQLite format 3", 16) == 0) return Db3Source::Open(path);
  if (std::memcmp(magic, "\x89MCAP0\r\n", 8) == 0) return McapSource::Open(path);
  return Ros1Source::Open(path);
}

}  // namespace activecal
