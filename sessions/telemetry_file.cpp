#include "sessions/telemetry_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>

#include <boost/crc.hpp>
#include <fcntl.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

namespace dorsa::sessions {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}

std::uint32_t get_u32(const std::byte* at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= std::to_integer<std::uint32_t>(at[i]) << (8 * i);
  return v;
}

std::uint32_t crc32(const std::byte* data, std::size_t size) {
  boost::crc_32_type crc;
  crc.process_bytes(data, size);
  return crc.checksum();
}

}  // namespace

std::string encode_telemetry_header(const Schema& schema, double control_period_s,
                                    TelemetryCompression compression) {
  json columns = json::array();
  for (const Column& c : schema.columns())
    columns.push_back({{"name", c.name}, {"type", type_name(c.type)}, {"unit", c.unit}});
  const bool zstd = compression == TelemetryCompression::zstd;
  const std::uint32_t version = zstd ? kTelemetryFormatVersion : kTelemetryFormatVersionPlain;
  json header{{"format", "dorsa-telemetry"},
              {"version", version},
              {"byte_order", "little"},
              {"frame", "u32 seq, record, u32 crc32(seq + record)"},
              {"record_bytes", schema.record_bytes()},
              {"frame_bytes", frame_bytes(schema)},
              {"control_period_s", control_period_s},
              {"columns", columns}};
  if (zstd) {
    header["compression"] = "zstd";
    header["block"] =
        "\"DTZB\", u32 frames, u32 raw bytes, u32 stored bytes, u32 crc32(previous 16 bytes + "
        "stored), stored = zstd(byte-shuffle(frame XOR previous frame of the block))";
  }
  const std::string text = header.dump();
  std::string out{kTelemetryMagic};
  put_u32(out, version);
  put_u32(out, static_cast<std::uint32_t>(text.size()));
  out += text;
  out.resize((out.size() + 7) / 8 * 8, '\0');
  return out;
}

void seal_frame(std::span<std::byte> frame) {
  const std::uint32_t crc = crc32(frame.data(), frame.size() - kFrameCrcBytes);
  std::byte* at = frame.data() + frame.size() - kFrameCrcBytes;
  for (int i = 0; i < 4; ++i)
    at[i] = static_cast<std::byte>((crc >> (8 * i)) & 0xFFu);
}

bool frame_intact(std::span<const std::byte> frame) {
  return crc32(frame.data(), frame.size() - kFrameCrcBytes) ==
         get_u32(frame.data() + frame.size() - kFrameCrcBytes);
}

namespace {

/// Frame k XOR frame k−1 (frame 0 as is), then byte b of every frame together: the transform of
/// a version 2 block, from `frames` into `out`.
void shuffle_deltas(const std::byte* frames, std::size_t count, std::size_t frame, std::byte* out) {
  for (std::size_t b = 0; b < frame; ++b) {
    std::byte previous{0};
    std::byte* column = out + b * count;
    for (std::size_t k = 0; k < count; ++k) {
      const std::byte value = frames[k * frame + b];
      column[k] = value ^ previous;
      previous = value;
    }
  }
}

void unshuffle_deltas(const std::byte* in, std::size_t count, std::size_t frame,
                      std::byte* frames) {
  for (std::size_t b = 0; b < frame; ++b) {
    std::byte previous{0};
    const std::byte* column = in + b * count;
    for (std::size_t k = 0; k < count; ++k) {
      previous = previous ^ column[k];
      frames[k * frame + b] = previous;
    }
  }
}

void put_u32_at(std::byte* at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    at[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}

}  // namespace

BlockEncoder::BlockEncoder(std::size_t frame_bytes, int level)
    : frame_(frame_bytes), level_(level), context_(ZSTD_createCCtx()) {}

BlockEncoder::~BlockEncoder() {
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(context_));
}

std::span<const std::byte> BlockEncoder::encode(std::span<const std::byte> frames) {
  const std::size_t count = frames.size() / frame_;
  const std::size_t raw = count * frame_;
  if (shuffled_.size() < raw) shuffled_.resize(raw);
  shuffle_deltas(frames.data(), count, frame_, shuffled_.data());
  const std::size_t bound = ZSTD_compressBound(raw);
  if (block_.size() < kBlockHeaderBytes + bound) block_.resize(kBlockHeaderBytes + bound);
  std::size_t stored =
      ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(context_), block_.data() + kBlockHeaderBytes, bound,
                        shuffled_.data(), raw, level_);
  if (ZSTD_isError(stored)) {
    // Cannot happen with a bound-sized buffer; keep the frames rather than lose them: a level-0
    // "compression" of raw bytes is still a valid zstd frame.
    stored = ZSTD_compress(block_.data() + kBlockHeaderBytes, bound, shuffled_.data(), raw, 1);
  }
  std::memcpy(block_.data(), kBlockMagic.data(), 4);
  put_u32_at(block_.data() + 4, static_cast<std::uint32_t>(count));
  put_u32_at(block_.data() + 8, static_cast<std::uint32_t>(raw));
  put_u32_at(block_.data() + 12, static_cast<std::uint32_t>(stored));
  boost::crc_32_type crc;
  crc.process_bytes(block_.data(), 16);
  crc.process_bytes(block_.data() + kBlockHeaderBytes, stored);
  put_u32_at(block_.data() + 16, crc.checksum());
  return {block_.data(), kBlockHeaderBytes + stored};
}

TelemetryFile::TelemetryFile(TelemetryFile&& other) noexcept {
  *this = std::move(other);
}

TelemetryFile& TelemetryFile::operator=(TelemetryFile&& other) noexcept {
  if (this != &other) {
    unmap();
    path_ = std::move(other.path_);
    schema_ = std::move(other.schema_);
    control_period_s_ = other.control_period_s_;
    map_ = std::exchange(other.map_, nullptr);
    map_bytes_ = std::exchange(other.map_bytes_, 0);
    data_offset_ = other.data_offset_;
    version_ = other.version_;
  }
  return *this;
}

TelemetryFile::~TelemetryFile() {
  unmap();
}

void TelemetryFile::unmap() {
  if (map_ != nullptr) ::munmap(const_cast<std::byte*>(map_), map_bytes_);
  map_ = nullptr;
  map_bytes_ = 0;
}

Status TelemetryFile::open(const fs::path& path, TelemetryFile& out) {
  const auto bad = [&](std::string_view why) {
    return Status::failure(fmt::format("{}: not a valid telemetry file: {}", path.string(), why));
  };
  FileDescriptor fd{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (!fd.valid()) return Status::failure(errno_message("cannot open", path, errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    return Status::failure(errno_message("cannot stat", path, errno));
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size < 16) return bad("shorter than its header");

  TelemetryFile file;
  file.path_ = path;
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd.get(), 0);
  if (map == MAP_FAILED) return Status::failure(errno_message("cannot map", path, errno));
  file.map_ = static_cast<const std::byte*>(map);
  file.map_bytes_ = size;
  // Read front to back: let the kernel read ahead (for_each also drops what it has passed).
  ::madvise(map, size, MADV_SEQUENTIAL);

  if (std::memcmp(file.map_, kTelemetryMagic.data(), kTelemetryMagic.size()) != 0)
    return bad("wrong magic (expected DORSATLM)");
  const std::uint32_t version = get_u32(file.map_ + 8);
  if (version != kTelemetryFormatVersion && version != kTelemetryFormatVersionPlain)
    return bad(fmt::format("format version {} (this dorsa reads {} and {})", version,
                           kTelemetryFormatVersionPlain, kTelemetryFormatVersion));
  file.version_ = version;
  const std::uint32_t text_bytes = get_u32(file.map_ + 12);
  if (16 + static_cast<std::size_t>(text_bytes) > size) return bad("header cut short");

  const std::string_view text{reinterpret_cast<const char*>(file.map_ + 16), text_bytes};
  const json header = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (header.is_discarded() || !header.is_object()) return bad("header is not JSON");
  if (!header.contains("columns") || !header["columns"].is_array() || header["columns"].empty())
    return bad("header has no columns");
  std::vector<Column> columns;
  for (const json& c : header["columns"]) {
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string() || !c.contains("type") ||
        !c["type"].is_string())
      return bad("a column without a name or type");
    const auto type = parse_type(c["type"].get<std::string>());
    if (!type)
      return bad(fmt::format("column {} has unknown type {}", c["name"].dump(), c["type"].dump()));
    columns.push_back({c["name"].get<std::string>(), *type, c.value("unit", std::string{})});
  }
  file.schema_ = Schema{std::move(columns)};
  if (header.value("frame_bytes", std::size_t{0}) != frame_bytes(file.schema_))
    return bad("frame size does not match its columns");
  if (version == kTelemetryFormatVersion && header.value("compression", std::string{}) != "zstd")
    return bad("format version 2 without its compression (zstd)");
  file.control_period_s_ = header.value("control_period_s", 0.0);
  if (!(file.control_period_s_ > 0.0) || !std::isfinite(file.control_period_s_))
    return bad("no valid control period");
  file.data_offset_ = (16 + static_cast<std::size_t>(text_bytes) + 7) / 8 * 8;
  if (file.data_offset_ > size) return bad("header cut short");
  out = std::move(file);
  return Status::success();
}

TelemetryScan TelemetryFile::for_each(
    const std::function<void(std::uint32_t, const std::byte*)>& visit) const {
  if (version_ == kTelemetryFormatVersion) return for_each_block(visit);
  TelemetryScan scan;
  const std::size_t frame = frame_bytes(schema_);
  const std::size_t body = map_bytes_ - data_offset_;
  const std::size_t whole = body / frame;
  scan.torn_bytes = body % frame;
  std::uint64_t expected_seq = 0;
  bool first = true;
  // Pages already visited are given back every few MiB, so reading a 2-hour session keeps a few
  // MiB resident instead of the whole file (the map is private and read-only: a page dropped is
  // simply read again if it is ever touched).
  constexpr std::size_t kReleaseBytes = std::size_t{8} << 20;
  const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  std::size_t released = 0;
  for (std::size_t i = 0; i < whole; ++i) {
    const std::size_t offset = data_offset_ + i * frame;
    if (offset - released >= kReleaseBytes) {
      const std::size_t until = offset / page * page;
      ::madvise(const_cast<std::byte*>(map_) + released, until - released, MADV_DONTNEED);
      released = until;
    }
    const std::byte* at = map_ + offset;
    if (!frame_intact({at, frame})) {
      ++scan.corrupt_frames;
      continue;
    }
    const std::uint32_t seq = get_u32(at);
    if (!first && seq > expected_seq) scan.missing_seq += seq - expected_seq;
    if (first && seq > 0) scan.missing_seq += seq;
    first = false;
    expected_seq = static_cast<std::uint64_t>(seq) + 1;
    ++scan.frames;
    if (visit) visit(seq, at + kFrameSeqBytes);
  }
  return scan;
}

TelemetryScan TelemetryFile::for_each_block(
    const std::function<void(std::uint32_t, const std::byte*)>& visit) const {
  TelemetryScan scan;
  const std::size_t frame = frame_bytes(schema_);
  std::vector<std::byte> raw, frames;
  std::uint64_t expected_seq = 0;
  bool first = true;
  ZSTD_DCtx* context = ZSTD_createDCtx();
  constexpr std::size_t kReleaseBytes = std::size_t{8} << 20;
  const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  std::size_t released = 0;
  const auto is_magic = [&](std::size_t at) {
    return at + 4 <= map_bytes_ && std::memcmp(map_ + at, kBlockMagic.data(), 4) == 0;
  };
  // Bytes that form no intact block are skipped up to the next block's magic; a damaged run
  // followed by a good block is a corrupt block, one that runs to the end is the torn tail.
  std::optional<std::size_t> damaged_from;
  std::size_t at = data_offset_;
  while (at < map_bytes_) {
    if (at - released >= kReleaseBytes) {
      const std::size_t until = at / page * page;
      ::madvise(const_cast<std::byte*>(map_) + released, until - released, MADV_DONTNEED);
      released = until;
    }
    const std::size_t left = map_bytes_ - at;
    bool good = is_magic(at) && left >= kBlockHeaderBytes;
    std::uint32_t count = 0, raw_bytes = 0, stored = 0;
    if (good) {
      count = get_u32(map_ + at + 4);
      raw_bytes = get_u32(map_ + at + 8);
      stored = get_u32(map_ + at + 12);
      good = count > 0 && raw_bytes == static_cast<std::uint64_t>(count) * frame &&
             kBlockHeaderBytes + static_cast<std::size_t>(stored) <= left;
    }
    if (good) {
      boost::crc_32_type crc;
      crc.process_bytes(map_ + at, 16);
      crc.process_bytes(map_ + at + kBlockHeaderBytes, stored);
      good = crc.checksum() == get_u32(map_ + at + 16);
    }
    if (good) {
      raw.resize(raw_bytes);
      const std::size_t got = ZSTD_decompressDCtx(context, raw.data(), raw.size(),
                                                  map_ + at + kBlockHeaderBytes, stored);
      good = !ZSTD_isError(got) && got == raw_bytes;
    }
    if (!good) {
      if (!damaged_from) damaged_from = at;
      ++at;
      while (at < map_bytes_ && !is_magic(at))
        ++at;
      continue;
    }
    if (damaged_from) {
      ++scan.corrupt_blocks;
      damaged_from.reset();
    }
    frames.resize(raw_bytes);
    unshuffle_deltas(raw.data(), count, frame, frames.data());
    for (std::size_t k = 0; k < count; ++k) {
      const std::byte* f = frames.data() + k * frame;
      if (!frame_intact({f, frame})) {
        ++scan.corrupt_frames;
        continue;
      }
      const std::uint32_t seq = get_u32(f);
      if (!first && seq > expected_seq) scan.missing_seq += seq - expected_seq;
      if (first && seq > 0) scan.missing_seq += seq;
      first = false;
      expected_seq = static_cast<std::uint64_t>(seq) + 1;
      ++scan.frames;
      if (visit) visit(seq, f + kFrameSeqBytes);
    }
    at += kBlockHeaderBytes + stored;
  }
  if (damaged_from) scan.torn_bytes += map_bytes_ - *damaged_from;
  ZSTD_freeDCtx(context);
  return scan;
}

TelemetryScan TelemetryFile::scan() const {
  return for_each({});
}

}  // namespace dorsa::sessions
