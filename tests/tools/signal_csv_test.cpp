// Reading a recorded signal from CSV and differentiating it offline (`dorsa differentiate`'s
// library half).
#include "engine/tools/signal_csv.hpp"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/tools/offline_differentiation.hpp"

namespace dorsa::engine {
namespace {

Result<RecordedSignal> read(const std::string& text, const std::string& column) {
  std::istringstream in(text);
  return read_signal_csv(in, "log.csv", column);
}

TEST(SignalCsv, ReadsTheColumnAndTheTimeColumn) {
  const Result<RecordedSignal> r =
      read("t, \"meas, alpha1\",other\r\n0, 1.5, x\r\n\r\n0.01,\"2.5\" ,y\n", "meas, alpha1");
  ASSERT_TRUE(r.ok()) << r.diagnostics[0].message;
  EXPECT_EQ(r.value->time_column, "t");
  EXPECT_EQ(r.value->t_s, (std::vector<double>{0.0, 0.01}));
  EXPECT_EQ(r.value->value, (std::vector<double>{1.5, 2.5}));
}

TEST(SignalCsv, SessionExportsTimeColumnIsRecognised) {
  const Result<RecordedSignal> r = read("t_s,meas_alpha1_deg\n0,1\n0.01,+2e0\n", "meas_alpha1_deg");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value->time_column, "t_s");
  EXPECT_EQ(r.value->value[1], 2.0);
}

TEST(SignalCsv, WithoutATimeColumn) {
  const Result<RecordedSignal> r = read("y\n1\n2\n", "y");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value->time_column.empty());
  EXPECT_TRUE(r.value->t_s.empty());
}

TEST(SignalCsv, UnknownColumnWithSuggestion) {
  const Result<RecordedSignal> r = read("t_s,meas_alpha1_deg\n0,1\n", "meas_alpha_1_deg");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics[0].line, 1u);
  EXPECT_NE(r.diagnostics[0].message.find("no column `meas_alpha_1_deg`"), std::string::npos);
  EXPECT_NE(r.diagnostics[0].message.find("did you mean `meas_alpha1_deg`?"), std::string::npos);
}

TEST(SignalCsv, NonNumericCellSaysRowAndColumn) {
  const Result<RecordedSignal> r = read("t,y\n0,1\n0.01,abc\n", "y");
  ASSERT_FALSE(r.ok());
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 6u);
  EXPECT_EQ(d.length, 3u);
  EXPECT_NE(d.message.find("row 2, column `y`: `abc` is not a finite number"), std::string::npos);
  // In the time column too, and empty or infinite cells.
  EXPECT_FALSE(read("t,y\nx,1\n", "y").ok());
  EXPECT_FALSE(read("t,y\n0,\n", "y").ok());
  EXPECT_FALSE(read("t,y\n0,inf\n", "y").ok());
  EXPECT_FALSE(read("t,y\n0,1 2\n", "y").ok());
}

TEST(SignalCsv, MalformedFiles) {
  EXPECT_NE(read("", "y").diagnostics[0].message.find("empty"), std::string::npos);
  EXPECT_NE(read("t,y\n", "y").diagnostics[0].message.find("no samples"), std::string::npos);
  const Result<RecordedSignal> r = read("t,y\n0,1\n1,2,3\n", "y");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics[0].line, 3u);
  EXPECT_NE(r.diagnostics[0].message.find("row 2 has 3 fields, the header 2"), std::string::npos);
  EXPECT_FALSE(read("t,\"y\n0,1\n", "y").ok());
}

// --- RFC 4180 ---------------------------------------------------------------------------------

/// The diagnostic of a file that must be rejected.
Diagnostic rejected(const std::string& text, const std::string& column = "y") {
  const Result<RecordedSignal> r = read(text, column);
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? Diagnostic{} : r.diagnostics.at(0);
}

TEST(SignalCsvRfc4180, AQuotedFieldHoldsLineBreaksAndLinesAreCountedAcrossThem) {
  const Result<RecordedSignal> r =
      read("t,y,note\r\n0,1,\"two\r\nlines\"\r\n0.01,2,\"a, \"\"quoted\"\" word\"\r\n", "y");
  ASSERT_TRUE(r.ok()) << r.diagnostics[0].message;
  EXPECT_EQ(r.value->value, (std::vector<double>{1.0, 2.0}));
  // After a field of two lines, an error is on its physical line: line 4, not record 3.
  const Diagnostic d = rejected("t,y,note\n0,1,\"a\nb\"\n0.01,abc,x\n");
  EXPECT_EQ(d.line, 4u);
  EXPECT_EQ(d.column, 6u);
  EXPECT_EQ(d.message, "row 2, column `y`: `abc` is not a finite number");
}

TEST(SignalCsvRfc4180, HeaderNamesMayHoldQuotesCommasAndLineBreaks) {
  const Result<RecordedSignal> r =
      read("t,\"say \"\"hi\"\", then\nbye\"\n0,1\n", "say \"hi\", then\nbye");
  ASSERT_TRUE(r.ok()) << r.diagnostics[0].message;
  EXPECT_EQ(r.value->value, (std::vector<double>{1.0}));
}

TEST(SignalCsvRfc4180, EveryLineEndingEndsARecord) {
  for (const char* text : {"t,y\r\n0,1\r\n0.01,2\r\n", "t,y\n0,1\n0.01,2", "t,y\r0,1\r0.01,2\r"}) {
    const Result<RecordedSignal> r = read(text, "y");
    ASSERT_TRUE(r.ok()) << text;
    EXPECT_EQ(r.value->value, (std::vector<double>{1.0, 2.0})) << text;
  }
  // A lone CR counts as a line in the positions too.
  EXPECT_EQ(rejected("t,y\r0,1\r0.01,x\r").line, 3u);
}

TEST(SignalCsvRfc4180, TextAfterAClosingQuoteIsAnErrorThere) {
  // It used to be dropped: "1"x read as 1.
  const Diagnostic d = rejected("t,y\n0,\"1\"x\n");
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 6u);
  EXPECT_NE(d.message.find("`x` after the closing quote of a field"), std::string::npos)
      << d.message;
  // Spaces after it are fine.
  EXPECT_TRUE(read("t,y\n0,\"1\"  \n", "y").ok());
}

TEST(SignalCsvRfc4180, AQuoteInsideAnUnquotedFieldIsAnError) {
  const Diagnostic d = rejected("t,y\n0,1\"2\n");
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 4u);
  EXPECT_NE(d.message.find("a quote inside an unquoted field"), std::string::npos) << d.message;
}

TEST(SignalCsvRfc4180, AQuoteNeverClosedIsReportedWhereItOpens) {
  const Diagnostic d = rejected("t,y\n0,1\n0.01,\"2\n0.02,3\n");
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 6u);
  EXPECT_EQ(d.message, "this quote is never closed: the field runs to the end of the file");
  const Diagnostic in_header = rejected("t,\"y\n0,1\n");
  EXPECT_EQ(in_header.line, 1u);
  EXPECT_EQ(in_header.column, 3u);
}

TEST(SignalCsvRfc4180, ARecordWithTooManyFieldsPointsAtTheFirstExtraOne) {
  const Diagnostic d = rejected("t,y\n0,1,2\n");
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 5u);
  EXPECT_EQ(d.message, "row 1 has 3 fields, the header 2");
}

TEST(OfflineDifferentiation, DifferentiatesASine) {
  RecordedSignal s;
  s.column = "y";
  for (int k = 0; k <= 1000; ++k)
    s.value.push_back(std::sin(k * 0.01));
  for (const Discretization scheme :
       {Discretization::explicit_euler, Discretization::implicit_euler}) {
    const Result<DifferentiatedSignal> r = differentiate(s, {0.01, 1.0, scheme});
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r.diagnostics.empty());
    EXPECT_EQ(r.value->t_s[500], 5.0);
    EXPECT_EQ(r.value->estimate[0], 0.0);
    EXPECT_EQ(r.value->derivative[0], 0.0);
    for (int k = 500; k <= 1000; ++k)
      EXPECT_NEAR(r.value->derivative[k], std::cos(k * 0.01), 0.04);
  }
}

TEST(OfflineDifferentiation, RejectsNonPositiveTAndL) {
  RecordedSignal s;
  s.value = {1.0, 2.0};
  Result<DifferentiatedSignal> r = differentiate(s, {0.0, 1.0, Discretization::explicit_euler});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.diagnostics[0].message.find("--T must be"), std::string::npos);
  r = differentiate(s, {0.01, -1.0, Discretization::explicit_euler});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.diagnostics[0].message.find("--L must be"), std::string::npos);
  EXPECT_FALSE(differentiate(s, {std::nan(""), 1.0, Discretization::explicit_euler}).ok());
}

TEST(OfflineDifferentiation, WarnsWhenTheTimeColumnDisagreesWithT) {
  RecordedSignal s;
  s.time_column = "t";
  s.t_s = {0.0, 0.02, 0.04};
  s.value = {0.0, 1.0, 2.0};
  Result<DifferentiatedSignal> r = differentiate(s, {0.01, 1.0, Discretization::explicit_euler});
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].severity, Severity::warning);
  EXPECT_NE(r.diagnostics[0].message.find("0.02 s a sample"), std::string::npos);
  EXPECT_EQ(r.value->t_s, s.t_s);  // the log's own times are kept
  r = differentiate(s, {0.02, 1.0, Discretization::explicit_euler});
  EXPECT_TRUE(r.diagnostics.empty());
  s.t_s = {0.0, 0.02, 0.01};
  r = differentiate(s, {0.005, 1.0, Discretization::explicit_euler});
  EXPECT_NE(r.diagnostics[0].message.find("does not increase"), std::string::npos);
}

}  // namespace
}  // namespace dorsa::engine
