// Whatever the bytes, the checker answers with diagnostics: binary garbage, 100,000 nested
// blocks, a 10 MB line, 10,000-digit numbers, huge counts, and thousands of random mutations of
// a real script. (How fast it answers is measured in bench/dsl, not here.)
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "dsl/dsl.hpp"
#include "dsl/language_limits.hpp"

namespace dorsa::dsl {
namespace {

/// Checks and renders, as `dorsa check` does; returns the rendered text.
std::string check_and_render(std::string_view text, Result<Plan>* out = nullptr) {
  Result<Plan> r = check_script(text, "robust.dorsa");
  std::ostringstream rendered;
  render(rendered, r.diagnostics, text);
  for (const Diagnostic& d : r.diagnostics) {
    EXPECT_FALSE(d.message.empty());
    EXPECT_LE(d.line, 1u + static_cast<std::uint32_t>(std::count(text.begin(), text.end(), '\n')));
  }
  EXPECT_LE(r.diagnostics.size(), 2 * 50u + 2);
  if (out != nullptr) *out = std::move(r);
  return rendered.str();
}

std::string random_bytes(std::size_t n, std::uint32_t seed, bool with_nul) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(with_nul ? 0 : 1, 255);
  std::string s(n, '\0');
  for (char& c : s)
    c = static_cast<char>(byte(rng));
  return s;
}

TEST(Robustness, BinaryGarbageGivesDiagnostics) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    for (const bool nul : {true, false}) {
      Result<Plan> r;
      check_and_render(random_bytes(100'000, seed, nul), &r);
      EXPECT_FALSE(r.ok());
      EXPECT_FALSE(r.diagnostics.empty());
    }
  }
}

TEST(Robustness, NulBytesAreOneError) {
  Result<Plan> r;
  check_and_render(std::string("hold 1 s\n\0\0\0hold", 16), &r);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_NE(r.diagnostics[0].message.find("NUL"), std::string::npos);
}

TEST(Robustness, HundredThousandNestedBlocks) {
  std::string text = "therapy \"deep\"\n";
  for (int i = 0; i < 100'000; ++i)
    text += "repeat 2 {";
  text += "hold 1 s";
  text += std::string(100'000, '}');
  Result<Plan> r;
  check_and_render(text, &r);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].message,
            "blocks nested deeper than 32 levels; the script is not read further");
  // Braces alone, opened or closed.
  Result<Plan> opening;
  check_and_render(std::string(100'000, '{'), &opening);
  EXPECT_FALSE(opening.ok());
  Result<Plan> closing;
  check_and_render(std::string(100'000, '}'), &closing);
  EXPECT_FALSE(closing.ok());
}

TEST(Robustness, NestedRepeatsAroundAnErrorAreNotUnrolled) {
  // 100^32 repetitions of nothing: reported, not walked.
  std::string text = "therapy \"deep\"\n";
  for (std::size_t i = 0; i < kMaxNestingDepth; ++i)
    text += "repeat 100 {\n";
  text += "flexon 10 deg in 5 s\nrepeat 3 { }\n";
  text += std::string(kMaxNestingDepth, '}');
  Result<Plan> r;
  check_and_render(text, &r);
  EXPECT_FALSE(r.ok());
}

TEST(Robustness, NestingUpToTheLimitIsRead) {
  std::string text = "therapy \"deep\"\n";
  for (std::size_t i = 0; i < kMaxNestingDepth; ++i)
    text += "repeat 1 {";
  text += "hold 1 s";
  text += std::string(kMaxNestingDepth, '}');
  Result<Plan> r;
  check_and_render(text, &r);
  EXPECT_TRUE(r.ok());
}

TEST(Robustness, TenMegabyteLines) {
  const std::size_t size = 10u << 20;
  // One word of 10 MB.
  Result<Plan> word;
  const std::string rendered = check_and_render(std::string(size, 'a'), &word);
  EXPECT_FALSE(word.ok());
  EXPECT_LT(rendered.size(), 2000u);  // the line is shown around the column, the word cut short
  // A comment of 10 MB, then a statement.
  Result<Plan> comment;
  check_and_render("therapy \"c\"\n#" + std::string(size, 'x') + "\nhold 1 s\n", &comment);
  EXPECT_TRUE(comment.ok());
  // Half a million statements on one line: too long a therapy, said once.
  std::string statements = "therapy \"s\" ";
  while (statements.size() < size)
    statements += "hold 1 s ";
  Result<Plan> many;
  check_and_render(statements, &many);
  ASSERT_FALSE(many.ok());
  EXPECT_EQ(many.diagnostics.size(), 1u);
  // Half a million errors on one line: the reader resumes at the next line, so one error.
  std::string errors;
  while (errors.size() < size)
    errors += "flexon 1 deg in 1 s ";
  Result<Plan> one;
  check_and_render(errors, &one);
  EXPECT_EQ(one.diagnostics.size(), 1u);
  // 400,000 lines of errors: capped.
  std::string lines;
  while (lines.size() < size)
    lines += "flexon 1 deg in 1 s\n";
  Result<Plan> capped;
  check_and_render(lines, &capped);
  EXPECT_EQ(capped.diagnostics.back().message, "too many errors: stopped after 50");
  // A therapy name of 10 MB.
  Result<Plan> name;
  check_and_render("therapy \"" + std::string(size, 'n') + "\"\nhold 1 s\n", &name);
  EXPECT_TRUE(name.ok());
}

TEST(Robustness, HundredThousandSegmentsOnOneLine) {
  // Positions are taken in source order, so a line of 100,000 statements is not rescanned for
  // each (that would be quadratic: minutes rather than a fraction of a second).
  std::string text = "therapy \"one line\" ";
  for (int i = 0; i < 99'995; ++i)
    text += "hold 0.01 s ";
  for (int i = 0; i < 5; ++i)
    text += "repeat 1 { hold 0.01 s } ";
  Result<Plan> r;
  check_and_render(text, &r);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value->segments.size(), 100'000u);
  EXPECT_EQ(r.value->segments.back().source.column, text.size() - 13);
  // 100,000 warnings on one line: 50 shown, the rest counted.
  std::string still = "therapy \"still\" ";
  for (int i = 0; i < 100'000; ++i)
    still += "neutral in 0.01 s ";
  Result<Plan> warned;
  check_and_render(still, &warned);
  ASSERT_TRUE(warned.ok());
  EXPECT_EQ(warned.diagnostics.back().message, "too many warnings: 99950 more not shown");
}

TEST(Robustness, HugeNumbersAndCounts) {
  const std::string digits(10'000, '7');
  for (const std::string& text :
       {"flexion " + digits + " deg in 10 s", "hold " + digits + " s",
        "repeat " + digits + " { hold 1 s }", "force limit " + digits + " N\nhold 1 s",
        "speed limit " + digits + " deg/s\nhold 1 s",
        "flexion 0." + digits + " deg in 10 s\nneutral in 10 s",
        "hold 0." + std::string(10'000, '0') + "1 s", std::string("repeat 4294967297 { hold 1 s }"),
        std::string("repeat 18446744073709551617 { hold 1 s }")}) {
    Result<Plan> r;
    check_and_render("therapy \"n\"\n" + text + "\n", &r);
    if (text.starts_with("flexion 0.")) {
      EXPECT_TRUE(r.ok());
    } else {
      EXPECT_FALSE(r.ok()) << text.substr(0, 40);
    }
  }
}

TEST(Robustness, InvalidUtf8AndControlCharacters) {
  for (const std::string& text :
       {std::string("hold 1 s \xc3\x28\n"), std::string("\xed\xa0\x80 hold 1 s"),
        std::string("\xf4\x90\x80\x80"), std::string("\xc0\xaf"),
        std::string("hold 1 s\x1b[2J\x07"), std::string("therapy \"\xe2\x80\"\nhold 1 s")}) {
    Result<Plan> r;
    const std::string rendered = check_and_render(text, &r);
    EXPECT_FALSE(r.ok()) << rendered;
    EXPECT_EQ(rendered.find('\x1b'), std::string::npos);  // never echoed to a terminal
  }
}

TEST(Robustness, CarriageReturnsAreBlanks) {
  Result<Plan> r;
  check_and_render("therapy \"cr\"\r\nhold\r1\rs\r\n", &r);
  EXPECT_TRUE(r.ok());
}

TEST(Robustness, TooLargeIsRefusedBeforeReading) {
  Result<Plan> r;
  check_and_render(std::string(kMaxScriptBytes + 1, ' '), &r);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].message,
            "the file is too large (16 MiB); a script may have at most 16 MiB");
}

TEST(Robustness, RandomMutationsOfARealScript) {
  std::ifstream in(std::string(DORSA_SOURCE_DIR) + "/examples/lumbar-mobilisation-b.dorsa");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string original = buffer.str();
  const std::string alphabet = "{}#\"\n \t0123456789.-,;/°abcdefghijklmnopqrstuvwxyz\xff\xc2";
  std::mt19937 rng(20261212);
  int rejected = 0, accepted = 0;
  for (int round = 0; round < 3000; ++round) {
    std::string text = original;
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 4) {
        case 0:
          text.erase(at, 1 + rng() % 5);
          break;
        case 1:
          text.insert(at, 1, alphabet[rng() % alphabet.size()]);
          break;
        case 2:
          text[at] = alphabet[rng() % alphabet.size()];
          break;
        default:
          text.insert(at, text.substr(rng() % text.size(), rng() % 40));
          break;
      }
    }
    Result<Plan> r;
    const std::string rendered = check_and_render(text, &r);
    if (!r.ok()) {
      // Rejected: with at least one error, shown as file:line:col: error: (or file: error: for
      // the whole file).
      ++rejected;
      ASSERT_TRUE(has_errors(r.diagnostics)) << text;
      EXPECT_NE(rendered.find("robust.dorsa:"), std::string::npos) << rendered;
      EXPECT_NE(rendered.find("error: "), std::string::npos) << rendered;
    } else {
      // Accepted: a plan the engine can run, every segment within the language's limits.
      ++accepted;
      ASSERT_FALSE(has_errors(r.diagnostics));
      double t_s = 0.0;
      for (const Segment& s : r.value->segments) {
        EXPECT_GE(s.duration_s, kControlTick_s) << text;
        EXPECT_LE(s.duration_s, kMaxSegmentDuration_s) << text;
        EXPECT_NEAR(s.start_s, t_s, 1e-6) << text;
        t_s = s.end_s();
      }
      EXPECT_LE(r.value->duration_s(), kMaxTherapyDuration_s) << text;
    }
    // The same text gives the same answer.
    EXPECT_EQ(check_and_render(text), rendered);
  }
  // Both kinds occurred: the mutations neither all miss the grammar nor all break it.
  EXPECT_GT(rejected, 300);
  EXPECT_GT(accepted, 30);
}

}  // namespace
}  // namespace dorsa::dsl
