// What the sessions screens show: the list (as `dorsa sessions`) and the review of one session:
// the figures of `dorsa report --json` (the same object, so the screen and the command cannot
// disagree), the per-joint table, the series behind its plots, and the events.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sessions/listing.hpp"
#include "sessions/session_reader.hpp"

namespace dorsa::app::console {

struct ReviewJoint {
  std::string name;
  std::string rms_error_deg, max_abs_error_deg, rms_velocity_error_deg_s, hold_peak_to_peak_deg;
};

struct ReviewView {
  nlohmann::json report;  ///< exactly `dorsa report --json`'s object
  std::vector<std::pair<std::string, std::string>> summary;  ///< label, value as shown
  std::vector<ReviewJoint> joints;
  /// One value per record, for the plots: eq. 31, max_j |δ_a,j| (deg), max_i |F_i| (N).
  std::vector<double> t_s, eq31, max_error_deg, max_pad_N;
  std::vector<std::string> events;  ///< "  12.50  pause  paused by the operator"
};

/// A figure as the screen prints it: "0.123" (`digits` decimals), "—"/"-" for null.
std::string figure(const nlohmann::json& value, int digits, bool unicode);

/// Reads the whole session once (figures, series, events). Long sessions keep one value per
/// record in each series: 8 bytes × 4 × records (23 MB for a 2-hour session).
ReviewView review_session(const sessions::Session& session, bool unicode);

/// The lines of `dorsa sessions` (a header, then one a session), as that command prints them.
std::vector<std::string> listing_lines(const std::vector<sessions::ListedSession>& sessions);

}  // namespace dorsa::app::console
