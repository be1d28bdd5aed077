#include "app/console/catalog.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "app/console/live_view.hpp"
#include "dsl/dsl.hpp"
#include "dsl/language_limits.hpp"
#include "dsl/patient_profile.hpp"
#include "dsl/text/text_file.hpp"
#include "engine/trajectory/segment_phase.hpp"

namespace dorsa::app::console {
namespace {

std::vector<std::filesystem::path> files_with(const std::filesystem::path& folder,
                                              std::string_view extension) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == extension && it->is_regular_file(ec)) out.push_back(it->path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<std::string> patient_limits(const PatientProfile& p, bool unicode) {
  const char* deg = unicode ? "\u00b0" : " deg";
  const char* le = unicode ? "\u2264" : "<=";
  std::vector<std::string> out;
  const auto& m = p.maxima;
  out.push_back(fmt::format("flexion {} {:.0f}{}, extension {} {:.0f}{}", le, m[0].positive_deg,
                            deg, le, m[0].negative_deg, deg));
  out.push_back(fmt::format("side flexion left {} {:.0f}{}, right {} {:.0f}{}", le,
                            m[1].positive_deg, deg, le, m[1].negative_deg, deg));
  out.push_back(fmt::format("rotation left {} {:.0f}{}, right {} {:.0f}{}", le, m[2].positive_deg,
                            deg, le, m[2].negative_deg, deg));
  out.push_back(p.speed_limit_deg_s
                    ? fmt::format("speed {} {:g}{}/s", le, *p.speed_limit_deg_s, deg)
                    : fmt::format("speed: default ({:g}{}/s)", kDefaultSpeedLimit_deg_s, deg));
  out.push_back(p.force_limit_N ? fmt::format("pad force {} {:g} N", le, *p.force_limit_N)
                                : std::string("pad force: the script's or the default"));
  if (p.height_m || p.mass_kg)
    out.push_back(fmt::format("{}{}", p.height_m ? fmt::format("{:g} m ", *p.height_m) : "",
                              p.mass_kg ? fmt::format("{:g} kg", *p.mass_kg) : ""));
  return out;
}

std::vector<PatientEntry> load_patients(const std::filesystem::path& folder, bool unicode) {
  std::vector<PatientEntry> out;
  for (const std::filesystem::path& path : files_with(folder, ".toml")) {
    PatientEntry entry;
    entry.path = path;
    const TextFile file = read_text_file(path.string(), dsl::kMaxProfileBytes);
    if (!file.text) {
      entry.problem = fmt::format("cannot read '{}': {}", path.string(), file.error);
    } else {
      Result<PatientProfile> profile = dsl::load_patient_profile(*file.text, path.string());
      std::ostringstream diagnostics;
      dsl::render(diagnostics, profile.diagnostics, *file.text);
      entry.problem = diagnostics.str();
      if (profile.ok()) {
        entry.profile = std::move(*profile.value);
        entry.limits = patient_limits(*entry.profile, unicode);
      }
    }
    out.push_back(std::move(entry));
  }
  return out;
}

std::vector<std::filesystem::path> list_therapies(const std::filesystem::path& folder) {
  return files_with(folder, ".dorsa");
}

TrunkPosture planned_posture(const Plan& plan, double t_s) {
  if (plan.segments.empty()) return kNeutral;
  const auto after = std::upper_bound(plan.segments.begin(), plan.segments.end(), t_s,
                                      [](double t, const Segment& s) { return t < s.start_s; });
  if (after == plan.segments.begin()) return plan.segments.front().from;
  const Segment& s = *std::prev(after);
  if (t_s >= s.end_s()) return s.to;
  if (s.kind == SegmentKind::hold || s.duration_s <= 0.0) return s.from;
  // The phase every axis of the segment follows, as the engine's references do (eq. 24–28).
  const double phase = engine::SegmentPhase(s.duration_s).at(t_s - s.start_s).p;
  TrunkPosture p;
  for (const TrunkAxis axis : kTrunkAxes)
    p[axis] = s.from[axis] == s.to[axis] ? s.from[axis]
                                         : s.from[axis] + (s.to[axis] - s.from[axis]) * phase;
  return p;
}

PlanPreview preview_plan(const Plan& plan, int samples, bool unicode) {
  PlanPreview preview;
  preview.duration_s = plan.duration_s();
  preview.peak_speed_deg_s = dsl::peak_speed_deg_s(plan);
  for (auto& axis : preview.axes_deg)
    axis.reserve(static_cast<std::size_t>(std::max(samples, 0)));
  for (int i = 0; i < samples; ++i) {
    const double t = samples > 1 ? preview.duration_s * i / (samples - 1) : 0.0;
    const TrunkPosture p = planned_posture(plan, t);
    for (const TrunkAxis axis : kTrunkAxes)
      preview.axes_deg[static_cast<std::size_t>(axis)].push_back(p[axis]);
  }
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment& s = plan.segments[i];
    double peak = 0.0;
    if (s.kind == SegmentKind::movement)
      for (const TrunkAxis axis : kTrunkAxes)
        peak = std::max(peak, sigmoid_peak_speed(s.to[axis] - s.from[axis], s.duration_s));
    preview.segments.push_back(
        {fmt::format("{:>3} {:>7.1f} s  {}", i + 1, s.start_s, describe_segment(s, unicode)),
         s.duration_s, peak});
  }
  return preview;
}

TherapyCheck check_therapy(const std::filesystem::path& script, const PatientProfile* patient,
                           const KinematicMap* map) {
  TherapyCheck check;
  const TextFile file = read_text_file(script.string(), dsl::kMaxScriptBytes);
  if (!file.text) {
    check.diagnostics = fmt::format("cannot read '{}': {}\n", script.string(), file.error);
    return check;
  }
  check.readable = true;
  // Named by its file name: the screen shows the folder above, and the line must fit 80 columns.
  Result<Plan> plan = dsl::check_script(*file.text, script.filename().string(), {patient, map});
  std::ostringstream diagnostics;
  dsl::render(diagnostics, plan.diagnostics, *file.text);
  check.diagnostics = diagnostics.str();
  check.ok = plan.ok();
  if (plan.ok()) {
    const auto warnings = static_cast<std::size_t>(
        std::count_if(plan.diagnostics.begin(), plan.diagnostics.end(),
                      [](const Diagnostic& d) { return d.severity == Severity::warning; }));
    check.summary = dsl::summary_line(*plan.value, warnings);
    check.plan = std::move(*plan.value);
  }
  return check;
}

}  // namespace dorsa::app::console
