// The telemetry file of a session (`telemetry.dtlm`): a self-describing header, then one
// fixed-size frame per tick, appended. Byte layout (docs/sessions.md, all little-endian):
//
//   header  "DORSATLM" | u32 format version | u32 n | n bytes of JSON (columns, types, units,
//           record and frame sizes, control period) | zero padding to a multiple of 8
//   frame   u32 seq | record (the columns packed in header order) | u32 CRC-32 of seq+record
//
// `seq` counts every record the control loop pushed, so a gap shows records the recorder had to
// drop. A frame whose CRC does not match (a torn write at the end after a crash, the zeros a
// power loss can leave) is skipped and counted; a partial frame at the end is ignored.
//
// Format version 2 (written by default) keeps the same header and frames but stores them in
// compressed blocks, one per flush of the recorder (a quarter second of session time):
//
//   block   "DTZB" | u32 frames | u32 raw bytes | u32 stored bytes | u32 CRC-32 of the 16 bytes
//           before it and the stored bytes | stored bytes: zstd of the block's frames, each
//           XORed with the frame before it in the block and then byte-shuffled (byte b of every
//           frame together), which turns slowly changing floats into runs zstd packs tightly
//
// Every block stands alone, so a crash costs at most the block being written, a damaged block
// costs only its quarter second (the reader finds the next block by its magic), and a reader
// streams the file block by block. Version 1 files (plain frames) are read as before.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sessions/columns.hpp"
#include "sessions/posix_file.hpp"

namespace dorsa::sessions {

inline constexpr std::string_view kTelemetryMagic = "DORSATLM";
inline constexpr std::uint32_t kTelemetryFormatVersion = 2;       ///< written by default
inline constexpr std::uint32_t kTelemetryFormatVersionPlain = 1;  ///< uncompressed frames
inline constexpr std::string_view kBlockMagic = "DTZB";
inline constexpr std::size_t kBlockHeaderBytes = 20;
inline constexpr std::size_t kFrameSeqBytes = 4;
inline constexpr std::size_t kFrameCrcBytes = 4;

inline std::size_t frame_bytes(const Schema& schema) {
  return kFrameSeqBytes + schema.record_bytes() + kFrameCrcBytes;
}

enum class TelemetryCompression : std::uint8_t {
  none,  ///< format version 1: plain frames
  zstd,  ///< format version 2: compressed blocks of frames
};

/// The header bytes of a telemetry file for `schema`, padded to a multiple of 8.
std::string encode_telemetry_header(const Schema& schema, double control_period_s,
                                    TelemetryCompression compression = TelemetryCompression::zstd);

/// Packs sealed frames into one block of format version 2. Holds its zstd context and buffers,
/// so that after the first blocks encoding allocates nothing (it runs on the recorder thread).
class BlockEncoder {
 public:
  explicit BlockEncoder(std::size_t frame_bytes, int level = 3);
  ~BlockEncoder();
  BlockEncoder(const BlockEncoder&) = delete;
  BlockEncoder& operator=(const BlockEncoder&) = delete;

  /// The block for `frames` whole frames; valid until the next call.
  std::span<const std::byte> encode(std::span<const std::byte> frames);

 private:
  std::size_t frame_;
  int level_;
  void* context_;  ///< ZSTD_CCtx
  std::vector<std::byte> shuffled_, block_;
};

/// Fills the CRC of a frame whose seq and record are in place (CRC-32, Boost.CRC).
void seal_frame(std::span<std::byte> frame);
bool frame_intact(std::span<const std::byte> frame);

/// What a scan of the frames found.
struct TelemetryScan {
  std::uint64_t frames = 0;          ///< intact frames
  std::uint64_t corrupt_frames = 0;  ///< whole frames with a bad CRC, skipped
  std::uint64_t torn_bytes = 0;      ///< a partial frame at the end, ignored
  std::uint64_t missing_seq = 0;     ///< records the writer counted but never wrote (dropped)
  std::uint64_t corrupt_blocks = 0;  ///< version 2: damaged blocks skipped (their frames lost)
};

/// A telemetry file opened for reading (memory-mapped, read-only).
class TelemetryFile {
 public:
  TelemetryFile() = default;
  TelemetryFile(TelemetryFile&&) noexcept;
  TelemetryFile& operator=(TelemetryFile&&) noexcept;
  TelemetryFile(const TelemetryFile&) = delete;
  TelemetryFile& operator=(const TelemetryFile&) = delete;
  ~TelemetryFile();

  /// Reads and checks the header; an error names the file and what is wrong with it.
  static Status open(const std::filesystem::path& path, TelemetryFile& out);

  const Schema& schema() const { return schema_; }
  double control_period_s() const { return control_period_s_; }
  const std::filesystem::path& path() const { return path_; }
  std::uint32_t format_version() const { return version_; }
  std::size_t file_bytes() const { return map_bytes_; }

  /// Calls `visit(seq, record)` for every intact frame in file order.
  TelemetryScan for_each(
      const std::function<void(std::uint32_t seq, const std::byte* record)>& visit) const;

  /// Counts intact frames and finds the last one without visiting them all through a callback.
  TelemetryScan scan() const;

 private:
  void unmap();
  TelemetryScan for_each_block(
      const std::function<void(std::uint32_t seq, const std::byte* record)>& visit) const;

  std::filesystem::path path_;
  Schema schema_;
  double control_period_s_ = 0.0;
  const std::byte* map_ = nullptr;
  std::size_t map_bytes_ = 0;
  std::size_t data_offset_ = 0;
  std::uint32_t version_ = kTelemetryFormatVersion;
};

}  // namespace dorsa::sessions
