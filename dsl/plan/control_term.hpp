// The parts of the control law (eq. 11 with the project's additions, docs/control.md "Term
// shares"): the engine reports the duty each carried every tick, the `term_<name>_duty` columns
// record it and the report prints each one's share of the command. Shared by engine/ (which
// writes them) and sessions/ (which reads them).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dsl/plan/named_enum.hpp"

namespace dorsa {

enum class ControlTerm : std::uint8_t { model, linear, integral, sliding, observer };

struct ControlTermInfo {
  ControlTerm value;
  std::string_view name;     ///< in column names (term_<name>_duty) and reports
  std::string_view meaning;  ///< for docs
};

/// Add a new term here (and to the enum): its column, its share in reports and the report's JSON
/// key follow from this row.
inline constexpr std::array kControlTerms{
    ControlTermInfo{ControlTerm::model, "model",
                    "the nominal model's feedforward: f_i, h_i of eq. 11, u_f of eq. 15"},
    ControlTermInfo{ControlTerm::linear, "linear", "k_p, k_d (eq. 23)"},
    ControlTermInfo{ControlTerm::integral, "integral", "the integral of the error (k_i)"},
    ControlTermInfo{ControlTerm::sliding, "sliding", "the twisting terms r1, r2 (eq. 11, 12)"},
    ControlTermInfo{ControlTerm::observer, "observer",
                    "the disturbance observer: −d̂/g_i from the chain's Kalman filter"},
};
static_assert(is_enum_table(kControlTerms), "kControlTerms: one row per ControlTerm, in order");

inline constexpr std::size_t kControlTermCount = kControlTerms.size();

/// One value per term, in kControlTerms order.
using PerControlTerm = std::array<double, kControlTermCount>;

constexpr std::string_view term_name(ControlTerm term) {
  return name_in(kControlTerms, term);
}

}  // namespace dorsa
