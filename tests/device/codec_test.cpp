// The wire format: CRC check value, COBS round trips, frames through garbage, corruption and
// truncation, fixed-point round trips. Randomized cases are seeded (rapidcheck, RC_PARAMS).
#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "device/codec/cobs.hpp"
#include "device/codec/crc16.hpp"
#include "device/codec/fixed_point.hpp"
#include "device/codec/frame_codec.hpp"
#include "device/codec/messages.hpp"

namespace dorsa::device {
namespace {

std::vector<std::uint8_t> wire(const Frame& f) {
  WireFrame w{};
  const std::size_t n = encode_frame(f, w);
  return {w.begin(), w.begin() + static_cast<std::ptrdiff_t>(n)};
}

std::vector<Frame> decode_all(const std::vector<std::uint8_t>& bytes, FrameDecoder& decoder) {
  std::vector<Frame> frames;
  for (const std::uint8_t b : bytes)
    if (decoder.push(b)) frames.push_back(decoder.frame());
  return frames;
}

Telemetry sample_telemetry(std::uint32_t tick) {
  Telemetry t;
  t.tick = tick;
  t.reference_sequence = static_cast<std::uint8_t>(tick * 7);
  t.state = MasterState::running;
  for (Eigen::Index j = 0; j < t.angle_deg.size(); ++j)
    t.angle_deg[j] = -40.0 + 3.7 * static_cast<double>(j) + 0.001 * (tick % 1000);
  for (std::size_t p = 0; p < kPadCount; ++p)
    t.pad_force_N[p] = 10.0 * static_cast<double>(p) - 12.34;
  return t;
}

TEST(Crc16, CcittFalseCheckValue) {
  constexpr std::string_view check = "123456789";
  std::uint16_t crc = kCrc16Initial;
  for (const char c : check)
    crc = crc16_update(crc, static_cast<std::uint8_t>(c));
  EXPECT_EQ(crc, 0x29B1);  // the catalogued check value of CRC-16/CCITT-FALSE
}

TEST(Cobs, KnownEncodings) {
  // Cheshire & Baker's examples.
  const std::array<std::uint8_t, 2> zeros{0, 0};
  std::array<std::uint8_t, 8> out{};
  ASSERT_EQ(cobs_encode(zeros, out), 3u);
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(out[2], 1);
  const std::array<std::uint8_t, 4> mixed{0x11, 0x22, 0x00, 0x33};
  ASSERT_EQ(cobs_encode(mixed, out), 5u);
  EXPECT_EQ(std::vector<std::uint8_t>(out.begin(), out.begin() + 5),
            (std::vector<std::uint8_t>{0x03, 0x11, 0x22, 0x02, 0x33}));
}

RC_GTEST_PROP(Cobs, RoundTripsAnyBytesWithoutZeros, (const std::vector<std::uint8_t>& in)) {
  RC_PRE(in.size() <= 600);
  std::vector<std::uint8_t> encoded(cobs_max_encoded_size(in.size()));
  const auto n = cobs_encode(in, encoded);
  RC_ASSERT(n.has_value());
  for (std::size_t i = 0; i < *n; ++i)
    RC_ASSERT(encoded[i] != 0);
  std::vector<std::uint8_t> decoded(in.size() + 1);
  const auto m = cobs_decode({encoded.data(), *n}, decoded);
  RC_ASSERT(m.has_value());
  RC_ASSERT(std::vector<std::uint8_t>(decoded.begin(), decoded.begin() + *m) == in);
}

RC_GTEST_PROP(Cobs, DecodingAnythingStaysInBounds, (const std::vector<std::uint8_t>& in)) {
  std::array<std::uint8_t, 64> out{};
  const auto m = cobs_decode(in, out);
  if (m) RC_ASSERT(*m <= out.size());
}

TEST(Frame, EveryTypeHasItsLayoutAndDistinctSeeds) {
  std::vector<std::uint8_t> seeds;
  for (const MessageLayout& layout : kMessageLayouts) {
    EXPECT_LE(layout.payload_bytes, kMaxPayloadBytes) << layout.name;
    seeds.push_back(message_seed(layout));
  }
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(std::adjacent_find(seeds.begin(), seeds.end()), seeds.end());
}

TEST(Frame, TelemetryRoundTripsWithinOneCount) {
  Frame f;
  const Telemetry sent = sample_telemetry(123456);
  encode(sent, f);
  f.sequence = 42;
  FrameDecoder decoder;
  const std::vector<Frame> frames = decode_all(wire(f), decoder);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].sequence, 42);
  const std::optional<Telemetry> got = decode_telemetry(frames[0]);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->tick, sent.tick);
  EXPECT_EQ(got->reference_sequence, sent.reference_sequence);
  EXPECT_EQ(got->state, sent.state);
  for (Eigen::Index j = 0; j < sent.angle_deg.size(); ++j)
    EXPECT_NEAR(got->angle_deg[j], sent.angle_deg[j], kAngleLsb_deg / 2 + 1e-12);
  for (std::size_t p = 0; p < kPadCount; ++p)
    EXPECT_NEAR(got->pad_force_N[p], sent.pad_force_N[p], kForceLsb_N / 2 + 1e-12);
  EXPECT_FALSE(decode_reference(frames[0]));  // a frame is read only as its own type
}

TEST(Frame, ReferenceSaturatesAndSaysSo) {
  Reference r;
  r.position_deg[3] = 500.0;  // beyond ±163.8°
  Frame f;
  encode(r, f);
  const std::optional<Reference> got = decode_reference(f);
  ASSERT_TRUE(got);
  EXPECT_NE(got->flags & kReferenceSaturated, 0);
  EXPECT_NEAR(got->position_deg[3], 32767 * kAngleLsb_deg, 1e-9);
}

TEST(Frame, BudgetAt115200Baud) {
  // docs/protocol.md's budget: 100 Hz each way at 11 520 bytes/s (8N1: 10 bits a byte).
  EXPECT_EQ(wire_frame_bytes(93), 100u);  // reference
  EXPECT_EQ(wire_frame_bytes(66), 73u);   // telemetry
  EXPECT_LE(100 * wire_frame_bytes(93), 11520u * 9 / 10);
}

TEST(Decoder, ResynchronisesAfterGarbageBeforeAndBetweenFrames) {
  std::mt19937 random(7);
  std::vector<std::uint8_t> stream;
  const auto junk = [&] {
    const int n = 1 + static_cast<int>(random() % 40);
    for (int i = 0; i < n; ++i)
      stream.push_back(static_cast<std::uint8_t>(random()));
  };
  junk();
  for (std::uint32_t k = 0; k < 50; ++k) {
    Frame f;
    encode(sample_telemetry(k), f);
    f.sequence = static_cast<std::uint8_t>(k);
    const std::vector<std::uint8_t> w = wire(f);
    stream.insert(stream.end(), w.begin(), w.end());
    if (k % 3 == 0) junk();
  }
  FrameDecoder decoder;
  const std::vector<Frame> frames = decode_all(stream, decoder);
  // A junk burst without a zero glues onto the next frame and costs it; one with a zero does not.
  EXPECT_GE(frames.size(), 50u - 18u);  // 18 bursts
  for (const Frame& f : frames)
    EXPECT_TRUE(decode_telemetry(f)) << int(f.sequence);
  EXPECT_GT(decoder.statistics().resyncs, 0u);
  EXPECT_EQ(decoder.statistics().frames, frames.size());
}

TEST(Decoder, EveryCorruptedFrameIsCountedNeverDelivered) {
  std::mt19937 random(11);
  std::size_t corrupted = 0;
  std::vector<std::uint8_t> stream;
  for (std::uint32_t k = 0; k < 2000; ++k) {
    Frame f;
    encode(sample_telemetry(k), f);
    std::vector<std::uint8_t> w = wire(f);
    if (k % 4 == 0) {  // one bit flipped in a byte other than the delimiter
      w[random() % (w.size() - 1)] ^= static_cast<std::uint8_t>(1U << (random() % 8));
      ++corrupted;
    }
    stream.insert(stream.end(), w.begin(), w.end());
  }
  FrameDecoder decoder;
  const std::vector<Frame> frames = decode_all(stream, decoder);
  const DecoderStatistics& s = decoder.statistics();
  // A flip that makes a zero splits a frame in two bad ones; one that clears a COBS code's bits
  // can swallow the next frame: in every case nothing corrupt is delivered.
  EXPECT_GE(frames.size(), 2000 - 2 * corrupted);
  EXPECT_LE(frames.size(), 2000 - corrupted);
  EXPECT_GE(s.crc_errors + s.malformed, corrupted);
  for (const Frame& f : frames) {
    const std::optional<Telemetry> t = decode_telemetry(f);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->tick % 4 == 0, false) << t->tick;  // only the intact frames
  }
}

TEST(Decoder, DropsARunWithoutDelimiterAndRecovers) {
  FrameDecoder decoder;
  for (int i = 0; i < 5000; ++i)
    decoder.push(0x55);
  EXPECT_EQ(decoder.statistics().oversized, 1u);
  Frame f;
  encode(sample_telemetry(9), f);
  std::vector<std::uint8_t> w = wire(f);
  w.insert(w.begin(), 0);  // the run ends
  EXPECT_EQ(decode_all(w, decoder).size(), 1u);
}

TEST(Messages, ConfigureAndJointGainsRoundTrip) {
  Configure c;
  c.watchdog_ms = 250;
  c.settings_hash = settings_hash("twisting text");
  ASSERT_TRUE(c.set_controller("twisting-paper-implicit"));
  EXPECT_FALSE(c.set_controller(std::string(30, 'x')));
  ASSERT_TRUE(c.set_controller("twisting-paper-implicit"));
  Frame f;
  encode(c, f);
  const std::optional<Configure> got = decode_configure(f);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->controller_name(), "twisting-paper-implicit");
  EXPECT_EQ(got->settings_hash, c.settings_hash);
  ConfigureJoint j;
  j.joint = 22;
  j.min_deg = -45.0;
  j.max_deg = 85.0;
  j.gains = {0.006, 0.003, 20.0, 0.0, 150.0, 0.5, 0.003, 10.0};
  encode(j, f);
  const std::optional<ConfigureJoint> back = decode_configure_joint(f);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->joint, 22);
  for (std::size_t i = 0; i < kGainCount; ++i)
    EXPECT_NEAR(back->gains[i], j.gains[i], kGainLsb / 2);
  f.payload[0] = 23;  // no such joint
  EXPECT_FALSE(decode_configure_joint(f));
}

RC_GTEST_PROP(Decoder, NeverDeliversAFrameFromRandomBytes,
              (const std::vector<std::uint8_t>& bytes)) {
  FrameDecoder decoder;
  std::size_t frames = 0;
  for (const std::uint8_t b : bytes)
    frames += decoder.push(b) ? 1 : 0;
  // 16-bit CRC and exact lengths: random bytes practically never make a frame.
  RC_ASSERT(frames <= 1u);
}

}  // namespace
}  // namespace dorsa::device
