// dorsa differentiate --csv IN --column NAME --T SECONDS --L VALUE [--scheme explicit|implicit]:
// the super-twisting differentiator (eq. 16 / 29, ERRATA signs) over a recorded signal, for
// engineers checking a sensor log before trusting L in the loop. CSV t,value,estimate,derivative
// on standard output.
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <ostream>
#include <string>

#include <fmt/format.h>

#include "app/command.hpp"
#include "app/exit_codes.hpp"
#include "dsl/dsl.hpp"
#include "engine/tools/offline_differentiation.hpp"
#include "engine/tools/signal_csv.hpp"

namespace dorsa::app {
namespace {

struct DifferentiateOptions {
  std::string csv;
  std::string column;
  double sample_s = 0.0;
  double lipschitz_bound = 0.0;
  std::string scheme = "explicit";
};

/// Diagnostics about the file render with its path and line; those about the arguments as
/// "dorsa: …".
void report(std::ostream& err, const Diagnostics& diagnostics) {
  for (const Diagnostic& d : diagnostics) {
    if (d.path.empty())
      err << "dorsa: " << (d.severity == Severity::error ? "error" : "warning") << ": " << d.message
          << '\n';
    else
      dsl::render(err, d, "");
  }
}

int run_differentiate(const DifferentiateOptions& options, const Context& context) {
  std::ostream& err = *context.err;
  std::ifstream file;
  std::istream* in = &std::cin;
  if (options.csv != "-") {
    errno = 0;
    file.open(options.csv, std::ios::binary);
    if (!file || std::filesystem::is_directory(options.csv)) {
      err << "dorsa: cannot read '" << options.csv << "': "
          << (std::filesystem::is_directory(options.csv) ? "it is a directory"
              : errno != 0                               ? std::strerror(errno)
                                                         : "cannot open it")
          << '\n';
      return kExitUsage;
    }
    in = &file;
  }
  const std::string path = options.csv == "-" ? "<stdin>" : options.csv;
  const Result<engine::RecordedSignal> signal = engine::read_signal_csv(*in, path, options.column);
  if (!signal.ok()) {
    report(err, signal.diagnostics);
    return kExitUsage;
  }
  const engine::DifferentiationOptions differentiation{
      options.sample_s, options.lipschitz_bound,
      options.scheme == "implicit" ? engine::Discretization::implicit_euler
                                   : engine::Discretization::explicit_euler};
  const Result<engine::DifferentiatedSignal> result =
      engine::differentiate(*signal.value, differentiation);
  report(err, result.diagnostics);
  if (!result.ok()) return kExitUsage;

  std::ostream& out = *context.out;
  const engine::DifferentiatedSignal& d = *result.value;
  out << "t,value,estimate,derivative\n";
  std::string rows;
  for (std::size_t k = 0; k < d.value.size(); ++k) {
    fmt::format_to(std::back_inserter(rows), "{},{},{},{}\n", d.t_s[k], d.value[k], d.estimate[k],
                   d.derivative[k]);
    if (rows.size() > (1u << 16)) out << rows, rows.clear();
  }
  out << rows << std::flush;
  if (!out) {
    err << "dorsa: cannot write the CSV to standard output\n";
    return kExitUsage;
  }
  return kExitOk;
}

}  // namespace

Command add_differentiate_command(CLI::App& parent, const Context& context) {
  auto options = std::make_shared<DifferentiateOptions>();
  CLI::App* cli = parent.add_subcommand(
      "differentiate",
      "Differentiate a recorded signal offline with the super-twisting differentiator");
  cli->add_option("--csv", options->csv,
                  "Input CSV with a header line (e.g. a `dorsa export`), or - for standard input")
      ->required();
  cli->add_option("--column", options->column, "Name of the column to differentiate")->required();
  cli->add_option("--T", options->sample_s,
                  "Sample time in seconds: the differentiator's step between rows (e.g. 0.01)")
      ->required();
  cli->add_option("--L", options->lipschitz_bound,
                  "Bound of the signal's second derivative, in its units per s² (gains "
                  "l_a = 1.5·sqrt(L), l_b = 1.1·L)")
      ->required();
  cli->add_option("--scheme", options->scheme,
                  "explicit (forward Euler, eq. 29, the default) or implicit (backward Euler: no "
                  "numerical chattering)")
      ->check(CLI::IsMember({"explicit", "implicit"}));
  cli->footer(
      "Writes CSV to standard output: t,value,estimate,derivative, one row per input row. t is "
      "the input's `t` column (else its `t_s` column, as `dorsa export` writes), else k·T. The "
      "differentiator is the pure one (no model input) and starts on the first sample with "
      "derivative 0; the explicit estimate at row k uses rows 0…k−1, the implicit one rows 0…k. "
      "See docs/control.md.\nExit status: 0 written, 2 usage error, an unreadable file, an "
      "unknown column, a cell that is not a number, or T or L not > 0.");
  return Command{cli, [options, &context] { return run_differentiate(*options, context); }};
}

}  // namespace dorsa::app
