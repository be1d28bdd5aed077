// The triple buffer between the control thread and the console: a reader never sees a torn
// value nor an older one than it saw before, and the writer never waits (seeded timing).
#include "app/console/triple_buffer.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <random>
#include <thread>

#include <gtest/gtest.h>

namespace dorsa::app::console {
namespace {

struct Payload {
  std::array<std::uint64_t, 64> words{};  // larger than a cache line: a torn copy would show
};

TEST(TripleBuffer, BeforeAnyPublishTheReaderSeesADefaultValue) {
  TripleBuffer<Payload> buffer;
  EXPECT_FALSE(buffer.take());
  EXPECT_EQ(buffer.front().words[0], 0u);
}

TEST(TripleBuffer, TheReaderTakesTheNewestAndOnlyOnce) {
  TripleBuffer<int> buffer;
  for (int v : {1, 2, 3}) {
    buffer.back() = v;
    buffer.publish();
  }
  ASSERT_TRUE(buffer.take());
  EXPECT_EQ(buffer.front(), 3);
  EXPECT_FALSE(buffer.take());
  EXPECT_EQ(buffer.front(), 3);
  buffer.back() = 4;
  buffer.publish();
  ASSERT_TRUE(buffer.take());
  EXPECT_EQ(buffer.front(), 4);
}

TEST(TripleBuffer, ConcurrentValuesAreWholeAndNeverGoBack) {
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    TripleBuffer<Payload> buffer;
    constexpr std::uint64_t kValues = 200'000;
    std::atomic<bool> done{false};
    std::thread writer([&] {
      std::mt19937 random(seed);
      for (std::uint64_t v = 1; v <= kValues; ++v) {
        buffer.back().words.fill(v);
        buffer.publish();
        if (random() % 1024 == 0) std::this_thread::yield();
      }
      done.store(true);
    });
    std::mt19937 random(seed * 7919u);
    std::uint64_t last = 0, taken = 0;
    for (;;) {
      const bool finished = done.load();  // read before the take: nothing published after it
      if (!buffer.take()) {
        if (finished) break;
        if (random() % 8 == 0) std::this_thread::yield();
        continue;
      }
      const Payload& p = buffer.front();
      for (const std::uint64_t w : p.words)
        ASSERT_EQ(w, p.words[0]) << "torn value, seed " << seed;
      ASSERT_GE(p.words[0], last) << "went back, seed " << seed;
      last = p.words[0];
      ++taken;
    }
    writer.join();
    EXPECT_EQ(last, kValues);  // the last value always arrives
    EXPECT_GT(taken, 0u);
  }
}

}  // namespace
}  // namespace dorsa::app::console
