// The telemetry file: its self-describing header, and what a reader does with a torn or damaged
// tail.
#include "sessions/telemetry_file.hpp"

#include <fstream>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "sessions/session_reader.hpp"
#include "tests/sessions/synthetic_session.hpp"

namespace dorsa::sessions {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

/// `compression`: none writes format version 1 (plain frames), whose byte layout the torn-tail
/// test edits; zstd (the default) is tested in clinical_test.cpp.
fs::path ten_second_session(const fs::path& root,
                            TelemetryCompression compression = TelemetryCompression::zstd) {
  RecorderOptions options;
  options.compression = compression;
  return testing::write_session(
      root, 1000,
      [](Record& r, const StandardColumnIds& ids, std::size_t k) {
        testing::fill_at_rest(r, ids, 0.01 * static_cast<double>(k));
        r.set(*ids.meas_deg[4], 0.5 * static_cast<double>(k));
        r.set(*ids.segment, static_cast<double>(k / 100));
      },
      {true}, {}, options);
}

TEST(TelemetryFile, HeaderDescribesEveryColumn) {
  TempDir tmp;
  const fs::path folder = ten_second_session(tmp.path());
  TelemetryFile file;
  ASSERT_TRUE(TelemetryFile::open(folder / "telemetry.dtlm", file).ok());
  const Schema expected{standard_columns({true})};
  ASSERT_EQ(file.schema().columns(), expected.columns());
  EXPECT_EQ(file.control_period_s(), 0.01);
  EXPECT_EQ(file.schema().columns()[0].name, "t_s");
  EXPECT_EQ(file.schema().columns()[0].type, ColumnType::f64);
  EXPECT_EQ(file.schema().columns()[1].type, ColumnType::i32);
  const auto meas = file.schema().find("meas_theta22_deg");
  ASSERT_TRUE(meas);
  EXPECT_EQ(file.schema().columns()[*meas].unit, "deg");

  std::size_t n = 0;
  const TelemetryScan scan = file.for_each([&](std::uint32_t seq, const std::byte* record) {
    EXPECT_EQ(seq, n);
    EXPECT_DOUBLE_EQ(read_value(file.schema(), record, 0), 0.01 * static_cast<double>(n));
    EXPECT_FLOAT_EQ(read_value(file.schema(), record, *meas), 0.5f * static_cast<float>(n));
    EXPECT_EQ(read_value(file.schema(), record, 1), static_cast<double>(n / 100));
    ++n;
  });
  EXPECT_EQ(scan.frames, 1000u);
  EXPECT_EQ(n, 1000u);
  EXPECT_EQ(scan.corrupt_frames + scan.torn_bytes + scan.missing_seq, 0u);
  // 200 standard columns with truth (the five term_*_duty, the nine of the identification and
  // the three yield_*_deg among them): 8 + 199 × 4 bytes of record, 8 of framing.
  EXPECT_EQ(frame_bytes(file.schema()), 8u + 199u * 4u + 8u);
}

TEST(TelemetryFile, TornTailIsDroppedAndCorruptFramesSkipped) {
  TempDir tmp;
  const fs::path folder = ten_second_session(tmp.path(), TelemetryCompression::none);
  const fs::path path = folder / "telemetry.dtlm";
  TelemetryFile file;
  ASSERT_TRUE(TelemetryFile::open(path, file).ok());
  const std::size_t frame = frame_bytes(file.schema());
  const std::size_t size = fs::file_size(path);
  const std::size_t data = size - 1000 * frame;
  {
    // Flip one byte in frame 500, and leave half a frame at the end as a crash mid-write would.
    const int fd = ::open(path.c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    char byte = 0;
    ASSERT_EQ(::pread(fd, &byte, 1, static_cast<off_t>(data + 500 * frame + 40)), 1);
    byte = static_cast<char>(byte ^ 0x10);
    ASSERT_EQ(::pwrite(fd, &byte, 1, static_cast<off_t>(data + 500 * frame + 40)), 1);
    std::vector<char> half(frame / 2, 'x');
    ASSERT_EQ(::pwrite(fd, half.data(), half.size(), static_cast<off_t>(size)),
              static_cast<ssize_t>(half.size()));
    // And a whole frame of zeros, what a power loss can leave past the last fdatasync.
    std::vector<char> zeros(frame, 0);
    ASSERT_EQ(::pwrite(fd, zeros.data(), zeros.size(), static_cast<off_t>(size + half.size())),
              static_cast<ssize_t>(zeros.size()));
    ::close(fd);
  }
  ASSERT_TRUE(TelemetryFile::open(path, file).ok());
  std::vector<std::uint32_t> seqs;
  const TelemetryScan scan =
      file.for_each([&](std::uint32_t seq, const std::byte*) { seqs.push_back(seq); });
  EXPECT_EQ(scan.frames, 999u);
  // The half frame shifts the zeros off the frame grid: two whole frames fail their CRC
  // (the flipped one, and the one made of half + zeros); the rest is a partial frame.
  EXPECT_EQ(scan.corrupt_frames, 2u);
  EXPECT_EQ(scan.torn_bytes, frame / 2);
  EXPECT_EQ(scan.missing_seq, 1u);  // seq 500 is gone
  EXPECT_EQ(seqs.back(), 999u);
}

TEST(TelemetryFile, RejectsWhatIsNotTelemetry) {
  TempDir tmp;
  const fs::path path = tmp.path() / "bad.dtlm";
  TelemetryFile file;
  Status s = TelemetryFile::open(path, file);
  EXPECT_NE(s.error.find("cannot open"), std::string::npos) << s.error;
  std::ofstream{path} << "hello, this is not telemetry at all";
  s = TelemetryFile::open(path, file);
  EXPECT_NE(s.error.find("magic"), std::string::npos) << s.error;
  std::ofstream{path, std::ios::trunc | std::ios::binary}
      << std::string{"DORSATLM\x01\x00\x00\x00\xff\x00\x00\x00{}", 18};
  s = TelemetryFile::open(path, file);
  EXPECT_NE(s.error.find("cut short"), std::string::npos) << s.error;
  std::string bad_json = std::string{"DORSATLM\x01\x00\x00\x00\x05\x00\x00\x00", 16} + "{oops";
  std::ofstream{path, std::ios::trunc | std::ios::binary} << bad_json;
  s = TelemetryFile::open(path, file);
  EXPECT_NE(s.error.find("not JSON"), std::string::npos) << s.error;
}

}  // namespace
}  // namespace dorsa::sessions
