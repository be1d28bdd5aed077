#include "sessions/html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include <fmt/format.h>

#include "dsl/plan/event_kind.hpp"
#include "dsl/plan/outcome.hpp"
#include "sessions/child_process.hpp"
#include "sessions/report.hpp"

namespace dorsa::sessions {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string fixed(const std::optional<double>& v, int decimals) {
  return v && std::isfinite(*v) ? fmt::format("{:.{}f}", *v, decimals) : "n/a";
}

/// Who reached the range, in a legend's or a caption's words.
std::string_view reached_words(ReachSource by) {
  return by == ReachSource::orthosis ? "orthosis's column (measured)" : "patient's trunk";
}

/// An axis name as words: "side_flexion" → "side flexion".
std::string axis_words(std::string name) {
  std::replace(name.begin(), name.end(), '_', ' ');
  return name;
}

/// A session's identified stiffness on one line of a table: "flexion 0.221, rotation 0.140".
std::string stiffness_words(const nlohmann::json& stiffness) {
  if (!stiffness.is_object()) return "-";
  std::string out;
  for (const IdentifiedAxis& a : identified_axes(stiffness))
    if (a.stiffness_N_m_per_deg)
      out += fmt::format("{}{} {:.3f}", out.empty() ? "" : ", ", axis_words(a.name),
                         *a.stiffness_N_m_per_deg);
  return out.empty() ? "-" : out;
}

/// A number for gnuplot's data files; "?" is declared missing.
std::string datum(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "?";
}

std::string gp_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text)
    if (c != '"' && c != '\\' && static_cast<unsigned char>(c) >= 0x20) out += c;
  return out + "\"";
}

/// Gnuplot scripts and their data, run as one gnuplot process that writes one SVG per figure.
class Plotter {
 public:
  Status open() { return TempFolder::create("dorsa-plots", dir_); }

  std::string data(const std::string& name, const std::string& rows) {
    const fs::path path = dir_.path() / (name + ".dat");
    FileDescriptor fd;
    if (Status s = open_private_file(path, false, false, fd); !s.ok())
      error_ = s.error;
    else if (Status w = write_all(fd.get(), rows.data(), rows.size(), path); !w.ok())
      error_ = w.error;
    return gp_string(path.filename().string());
  }

  void figure(const std::string& name, int width, int height, const std::string& body) {
    names_.push_back(name);
    script_ += fmt::format(
        "reset\n"
        "set terminal svg size {},{} dynamic noenhanced font \"DejaVu Sans,11\" "
        "background rgb \"white\"\n"
        "set output {}\n"
        "set datafile missing \"?\"\n"
        "set border 3 lw 1 lc rgb \"#555555\"\n"
        "set tics nomirror out scale 0.6\n"
        "set grid ytics lc rgb \"#e3e3e3\" lw 1 lt 1\n"
        "set key top right noopaque samplen 2.5 spacing 1.1 font \",10\"\n"
        "set linetype 1 lc rgb \"#1f77b4\" lw 2\n"
        "set linetype 2 lc rgb \"#ff7f0e\" lw 2\n"
        "set linetype 3 lc rgb \"#2ca02c\" lw 2\n"
        "set linetype 4 lc rgb \"#d62728\" lw 2\n"
        "set linetype 5 lc rgb \"#9467bd\" lw 2\n"
        "set linetype 6 lc rgb \"#8c564b\" lw 2\n"
        "set linetype 7 lc rgb \"#222222\" lw 1.5 dt 2\n"
        "{}\n"
        "unset output\n",
        width, height, gp_string(name + ".svg"), body);
  }

  Status run(const RenderOptions& options, std::map<std::string, std::string>& svgs) {
    if (!error_.empty()) return Status::failure(error_);
    if (names_.empty()) return Status::success();
    const fs::path script = dir_.path() / "plots.gp";
    {
      FileDescriptor fd;
      if (Status s = open_private_file(script, false, false, fd); !s.ok()) return s;
      if (Status s = write_all(fd.get(), script_.data(), script_.size(), script); !s.ok()) return s;
    }
    ChildResult child;
    if (Status s = run_child({options.gnuplot, "plots.gp"}, dir_.path(), options.limit, child);
        !s.ok())
      return Status::failure("the plots could not be drawn: " + s.error +
                             " (gnuplot comes with Debian's gnuplot-nox; scripts/install-deps.sh)");
    for (const std::string& name : names_) {
      std::string svg;
      if (Status s = read_file(dir_.path() / (name + ".svg"), svg); !s.ok()) return s;
      // Inline: the XML prolog and doctype belong to a file, not to an element of a page.
      if (const std::size_t at = svg.find("<svg"); at != std::string::npos) svg.erase(0, at);
      svgs[name] = std::move(svg);
    }
    return Status::success();
  }

 private:
  TempFolder dir_;
  std::string script_;
  std::vector<std::string> names_;
  std::string error_;
};

constexpr std::string_view kStyle = R"css(
:root { --ink:#1d2430; --muted:#5b6472; --line:#d7dce3; --band:#f3f5f8; --ok:#1b7f3b; --warn:#a86300; --bad:#b3261e; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", "Liberation Sans", Arial, sans-serif; color: var(--ink); margin: 0 auto; max-width: 60rem; padding: 1.5rem; font-size: 11pt; line-height: 1.4; }
h1 { font-size: 1.5rem; margin: 0 0 .2rem; }
h2 { font-size: 1.15rem; border-bottom: 2px solid var(--ink); padding-bottom: .15rem; margin: 1.6rem 0 .6rem; }
h3 { font-size: 1rem; margin: 1rem 0 .4rem; }
.sub { color: var(--muted); margin: 0 0 1rem; }
table { border-collapse: collapse; width: 100%; margin: .3rem 0 .8rem; }
th, td { text-align: left; padding: .25rem .5rem; border-bottom: 1px solid var(--line); vertical-align: top; }
th { background: var(--band); font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
dl.facts { display: grid; grid-template-columns: max-content 1fr max-content 1fr; gap: .2rem 1rem; margin: 0; }
dl.facts dt { color: var(--muted); }
dl.facts dd { margin: 0; }
.badge { display: inline-block; padding: .05rem .5rem; border-radius: .7rem; font-weight: 600; color: white; }
.badge.ok { background: var(--ok); } .badge.warn { background: var(--warn); } .badge.bad { background: var(--bad); }
.note { color: var(--muted); font-size: .9rem; }
.over { color: var(--bad); font-weight: 600; }
figure { margin: .5rem 0 1rem; break-inside: avoid; page-break-inside: avoid; }
figure svg { width: 100%; height: auto; }
figcaption { color: var(--muted); font-size: .9rem; }
section { break-inside: auto; }
.engineer { font-size: .92rem; }
#progress { font-size: .8rem; }
#progress th, #progress td { padding: .2rem .3rem; }
#progress th.num { white-space: normal; }
footer { color: var(--muted); font-size: .8rem; margin-top: 2rem; border-top: 1px solid var(--line); padding-top: .4rem; }
@page { size: A4; margin: 14mm 12mm; }
@media print {
  body { max-width: none; padding: 0; font-size: 10pt; }
  h2 { break-after: avoid; page-break-after: avoid; }
  .engineer { break-before: page; page-break-before: always; }
  tr { break-inside: avoid; }
}
)css";

std::string page(const std::string& title, const std::string& body) {
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n{}</body>\n</html>\n",
      html_escape(title), kStyle, body);
}

/// A clinician's words for an outcome and the badge's tone; outcomes without a row (new ones)
/// read as the meaning kOutcomes gives them, in the "bad" tone.
struct OutcomeWording {
  Outcome outcome;
  std::string_view words, tone;
};
constexpr std::array kOutcomeWording{
    OutcomeWording{Outcome::running, "being recorded", "warn"},
    OutcomeWording{Outcome::completed, "completed", "ok"},
    OutcomeWording{Outcome::stopped, "stopped by the therapist", "warn"},
    OutcomeWording{Outcome::safety_stop, "stopped by the safety supervisor", "bad"},
    OutcomeWording{Outcome::fault, "stopped by a fault", "bad"},
    OutcomeWording{Outcome::failed, "failed (dorsa error)", "bad"},
    OutcomeWording{Outcome::interrupted, "interrupted (cut off)", "bad"},
    OutcomeWording{Outcome::link_lost, "stopped: the link to the orthosis was lost", "bad"},
};

std::string outcome_badge(const std::string& outcome, bool alive) {
  std::string words = outcome;
  std::string_view tone = "bad";
  if (const std::optional<Outcome> known = alive ? Outcome::running : parse_outcome(outcome)) {
    for (const OutcomeInfo& info : kOutcomes)
      if (info.value == *known) words = std::string{info.meaning};
    for (const OutcomeWording& w : kOutcomeWording)
      if (w.outcome == *known) words = std::string{w.words}, tone = w.tone;
  }
  return fmt::format("<span class=\"badge {}\" data-key=\"outcome\">{}</span>", tone,
                     html_escape(words));
}

std::string patient_words(const PatientDisplay& p) {
  std::string out = p.name.empty() ? html_escape(p.id)
                                   : fmt::format("{} <span class=\"note\">({})</span>",
                                                 html_escape(p.name), html_escape(p.id));
  if (p.born_year) out += fmt::format(", born {}", *p.born_year);
  return out;
}

std::string plant_words(const Manifest& m) {
  const std::string& kind = m.plant_kind;
  const std::string& model = m.plant_model;
  if (kind == "sim")
    return fmt::format("Simulator (MuJoCo model of the orthosis), body: {}", html_escape(model));
  if (kind == "device") return fmt::format("Orthosis {}", html_escape(model));
  return html_escape(kind + " " + model);
}

bool moves(const std::vector<double>& plan, const std::vector<double>& trunk) {
  double most = 0.0;
  for (double v : plan)
    if (std::isfinite(v)) most = std::max(most, std::abs(v));
  for (double v : trunk)
    if (std::isfinite(v)) most = std::max(most, std::abs(v));
  return most >= 0.5;
}

/// "shoulder left" for "shoulder_left".
std::string pad_words(std::size_t pad) {
  std::string words{pad_name(pad)};
  std::replace(words.begin(), words.end(), '_', ' ');
  return words;
}

struct Interval {
  double from, to;
};

}  // namespace

RenderOptions render_options_from_environment(std::string software_version) {
  RenderOptions options;
  if (const char* g = std::getenv("DORSA_GNUPLOT"); g != nullptr && *g != '\0') options.gnuplot = g;
  if (const char* c = std::getenv("DORSA_CHROMIUM"); c != nullptr && *c != '\0')
    options.chromium = c;
  options.software_version = std::move(software_version);
  return options;
}

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

Status session_html(const Session& session, const Metrics& x, const ClinicalSummary& c,
                    const PatientDisplay& patient, const RenderOptions& options,
                    std::string& html) {
  const Manifest& m = session.manifest();
  const json report = report_json(session, x);
  const PlotSeries& s = c.series;
  const double span_s = s.t_s.empty() ? 0.0 : s.t_s.back() - s.t_s.front();
  const bool minutes = span_s > 180.0;
  const double t_scale = minutes ? 1.0 / 60.0 : 1.0;
  const std::string t_label = minutes ? "time (min)" : "time (s)";

  // Force holds as intervals, abandoned movements as instants, from the clinical events.
  std::vector<Interval> holds;
  std::vector<double> abandoned;
  double open_hold = std::nan("");  // NaN: no hold open
  for (const ClinicalEvent& e : c.events) {
    if (e.kind == event_name(EventKind::force_hold)) open_hold = e.t_s;
    if (e.kind == event_name(EventKind::force_release) && std::isfinite(open_hold)) {
      holds.push_back({open_hold, e.t_s});
      open_hold = std::nan("");
    }
    if (abandons_movement(e.kind)) abandoned.push_back(e.t_s);
  }
  if (std::isfinite(open_hold) && !s.t_s.empty()) holds.push_back({open_hold, s.t_s.back()});

  Plotter plot;
  if (Status st = plot.open(); !st.ok()) return st;
  std::string marks;
  for (const Interval& h : holds)
    marks += fmt::format(
        "set object rect from {:.6g}, graph 0 to {:.6g}, graph 1 fc rgb \"#f8d7d5\" fs solid 0.7 "
        "noborder behind\n",
        h.from * t_scale, h.to * t_scale);
  for (double a : abandoned)
    marks += fmt::format(
        "set arrow from {0:.6g}, graph 0 to {0:.6g}, graph 1 nohead lc rgb \"#b3261e\" lw 1.5 dt 3 "
        "front\n",
        a * t_scale);

  // Trunk axes: plan against what reached (the trunk, or the orthosis's column), one panel per
  // axis that moves.
  std::vector<std::size_t> axes;
  for (std::size_t a = 0; a < kTrunkAxisCount; ++a)
    if (moves(s.plan_deg[a], s.reached_deg[a])) axes.push_back(a);
  if (!axes.empty()) {
    std::string rows;
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      rows += datum(s.t_s[i] * t_scale);
      for (std::size_t a = 0; a < kTrunkAxisCount; ++a)
        rows += " " + datum(s.plan_deg[a][i]) + " " + datum(s.reached_deg[a][i]);
      rows += "\n";
    }
    const std::string file = plot.data("trunk", rows);
    constexpr std::array<std::string_view, 3> names{"flexion (+) / extension (-)",
                                                    "side flexion left (+) / right (-)",
                                                    "rotation left (+) / right (-)"};
    std::string body = fmt::format(
        "set multiplot layout {},1 margins 0.08,0.98,0.1,0.97 spacing 0,0.06\n", axes.size());
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const std::size_t a = axes[k];
      body += marks;
      body += fmt::format("set ylabel \"{} (deg)\"\n", names[a]);
      body += k + 1 == axes.size() ? fmt::format("set xlabel \"{}\"\n", t_label) : "unset xlabel\n";
      body += fmt::format("plot {} using 1:{} with lines lt 7 title \"planned\"", file, 2 + 2 * a);
      if (c.range.reached_known())
        body += fmt::format(", '' using 1:{} with lines lt 1 title \"{}\"", 3 + 2 * a,
                            reached_words(c.range.reached_by));
      body += "\n";
    }
    body += "unset multiplot\n";
    plot.figure("trunk", 900, 190 + 170 * static_cast<int>(axes.size()), body);
  }

  // Pad forces against the lowest limit in force.
  {
    std::string rows;
    bool any = false;
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      rows += datum(s.t_s[i] * t_scale);
      for (std::size_t p = 0; p < kPadCount; ++p) {
        rows += " " + datum(s.pad_N[p][i]);
        any = any || std::isfinite(s.pad_N[p][i]);
      }
      rows += " " + datum(s.force_limit_N[i]) + "\n";
    }
    if (any) {
      const std::string file = plot.data("forces", rows);
      std::string body = marks + fmt::format(
                                     "set xlabel \"{}\"\nset ylabel \"pad force (N)\"\n"
                                     "set yrange [0:*]\nset key outside right top\n",
                                     t_label);
      body += "plot ";
      for (std::size_t p = 0; p < kPadCount; ++p)
        body += fmt::format("{}{} using 1:{} with lines lt {} lw 1.5 title {}", p ? ", " : "",
                            p ? "''" : file, 2 + p, 1 + p, gp_string(pad_words(p)));
      if (c.plan_known) body += ", '' using 1:8 with lines lt 4 lw 2 dt 2 title \"limit\"";
      body += "\n";
      plot.figure("forces", 900, 340, body);
    }
  }

  // Range of motion: planned against reached, per direction the plan used.
  {
    std::string rows;
    for (const DirectionRange& d : c.range.directions) {
      if (!d.planned_deg || *d.planned_deg < 0.5) continue;
      rows += fmt::format("{} {} {}\n", gp_string(direction_words(d.name)), datum(*d.planned_deg),
                          c.range.reached_known() && d.achieved_deg ? datum(*d.achieved_deg) : "?");
    }
    if (!rows.empty()) {
      const std::string file = plot.data("rom", rows);
      plot.figure("rom", 900, 300,
                  "set style data histograms\nset style histogram clustered gap 1.5\n"
                  "set style fill solid 0.85 border -1\nset boxwidth 0.9\nset yrange [0:*]\n"
                  "set ylabel \"range of motion (deg)\"\nset grid ytics\nset xtics scale 0\n" +
                      fmt::format("plot {} using 2:xtic(1) lt 7 lc rgb \"#9aa5b1\" title "
                                  "\"planned\", '' using 3 lt 1 title \"reached\"\n",
                                  file));
    }
  }

  std::map<std::string, std::string> svgs;
  if (Status st = plot.run(options, svgs); !st.ok()) return st;

  std::string b;
  const auto add = [&b](const std::string& text) { b += text; };
  add("<header>\n<h1>Therapy session report</h1>\n");
  add(fmt::format("<p class=\"sub\">{} &middot; {}</p>\n", html_escape(m.therapy),
                  html_escape(m.start_utc)));
  add("<dl class=\"facts\">\n");
  add(fmt::format("<dt>Patient</dt><dd data-key=\"patient\">{}</dd>\n", patient_words(patient)));
  add(fmt::format("<dt>Outcome</dt><dd>{}</dd>\n",
                  outcome_badge(std::string{outcome_name(m.outcome)}, session.writer_alive())));
  add(fmt::format("<dt>Therapy</dt><dd data-key=\"therapy\">{}</dd>\n", html_escape(m.therapy)));
  add(fmt::format("<dt>Duration</dt><dd data-key=\"duration\">{}</dd>\n",
                  x.duration_s >= 120 ? fmt::format("{:.1f} min", x.duration_s / 60.0)
                                      : fmt::format("{:.1f} s", x.duration_s)));
  add(fmt::format("<dt>Date (UTC)</dt><dd data-key=\"start\">{} &ndash; {}</dd>\n",
                  html_escape(m.start_utc), html_escape(m.end_utc.value_or("-"))));
  add(fmt::format("<dt>Run on</dt><dd data-key=\"plant\">{}</dd>\n", plant_words(m)));
  add("</dl>\n");
  if (!report["end_reason"].is_null())
    add(fmt::format(
        "<p><strong>Why it ended early:</strong> {} at {:.1f} s &mdash; {}</p>\n",
        html_escape(report["end_reason"]["kind"].get<std::string>()),
        report["end_reason"]["t_s"].is_number() ? report["end_reason"]["t_s"].get<double>() : 0.0,
        html_escape(report["end_reason"]["message"].get<std::string>())));
  if (m.interrupted)
    add(
        fmt::format("<p class=\"over\">This session was cut off: dorsa ended without closing it. "
                    "What was recorded until {} s is shown.</p>\n",
                    fixed(m.interrupted->last_t_s, 1)));
  add("</header>\n");

  // Range of motion.
  add("<section>\n<h2>Range of motion</h2>\n");
  add("<table id=\"range\"><tr><th>Direction</th><th class=\"num\">Planned (&deg;)</th>"
      "<th class=\"num\">Reached (&deg;)</th><th class=\"num\">Reached / planned</th></tr>\n");
  for (const DirectionRange& d : c.range.directions) {
    if (!d.planned_deg || *d.planned_deg < 0.5) continue;
    const std::optional<double> reached =
        c.range.reached_known() ? d.achieved_deg : std::optional<double>{};
    add(fmt::format(
        "<tr><td>{}</td><td class=\"num\" data-key=\"planned-{}\">{}</td>"
        "<td class=\"num\" data-key=\"reached-{}\">{}</td><td class=\"num\">{}</td></tr>\n",
        html_escape(direction_words(d.name)), d.name, fixed(d.planned_deg, 1), d.name,
        fixed(reached, 1),
        reached ? fmt::format("{:.0f} %", 100.0 * *reached / *d.planned_deg) : "n/a"));
  }
  add("</table>\n");
  if (c.range.reached_by == ReachSource::orthosis)
    add("<p class=\"note\">Reached: the orthosis's column as its sensors measured it. The "
        "patient's trunk itself lags it by the pads' and the tissue's give; the orthosis has no "
        "sensor of the trunk.</p>\n");
  else if (!c.range.reached_known())
    add("<p class=\"note\">Reached: not measured on this plant (the orthosis has no sensor of the "
        "patient's trunk itself).</p>\n");
  if (svgs.count("rom"))
    add("<figure>" + svgs["rom"] +
        fmt::format("<figcaption>Range of motion per direction: planned against reached by the "
                    "{}.</figcaption></figure>\n",
                    reached_words(c.range.reached_by)));

  // Movements and repetitions.
  add("<h3>Movements and repetitions</h3>\n");
  if (!c.plan_known) {
    add("<p class=\"note\">Not available: " + html_escape(c.plan_problem) + "</p>\n");
  } else if (c.movements.empty()) {
    add("<p class=\"note\">The therapy has no movement away from neutral.</p>\n");
  } else {
    add("<table id=\"movements\"><tr><th>Movement</th><th class=\"num\">Repetitions done / "
        "planned</th><th class=\"num\">Planned (&deg;)</th><th class=\"num\">Best reached "
        "(&deg;)</th><th>Reached per repetition (&deg;)</th><th "
        "class=\"num\">Abandoned</th></tr>\n");
    for (std::size_t i = 0; i < c.movements.size(); ++i) {
      const MovementFigures& mv = c.movements[i];
      std::optional<double> best;
      std::string each;
      for (double a : mv.achieved_deg) {
        if (!best || a > *best) best = a;
        each += fmt::format("{}{:.1f}", each.empty() ? "" : ", ", a);
      }
      add(fmt::format(
          "<tr><td>{}</td><td class=\"num\" data-key=\"reps-{}\">{} / {}</td><td class=\"num\">"
          "{:.1f}</td><td class=\"num\" data-key=\"best-{}\">{}</td><td>{}</td><td class=\"num\">{}"
          "</td></tr>\n",
          html_escape(mv.label), i, mv.done_reps, mv.planned_reps, mv.planned_deg, i,
          c.range.reached_known() ? fixed(best, 1) : "n/a", each.empty() ? "-" : each,
          mv.abandoned));
    }
    add("</table>\n");
  }
  if (svgs.count("trunk"))
    add("<figure>" + svgs["trunk"] +
        fmt::format("<figcaption>The trunk over time: planned (dashed) against the {}. Shaded: "
                    "force holds; dotted red lines: abandoned movements.</figcaption></figure>\n",
                    reached_words(c.range.reached_by)));
  add("</section>\n");

  // Forces.
  add("<section>\n<h2>Pad forces</h2>\n");
  add("<table id=\"forces\"><tr><th>Pad</th><th class=\"num\">Highest (N)</th><th class=\"num\">"
      "Limit (N)</th></tr>\n");
  for (std::size_t p = 0; p < kPadCount; ++p) {
    const auto& high = c.range.max_pad_force_N[p];
    const auto& limit = c.force_limit_N[p];
    const bool over = high && limit && *high > *limit;
    add(fmt::format(
        "<tr><td>{}</td><td class=\"num{}\" data-key=\"force-{}\">{}</td>"
        "<td class=\"num\">{}</td></tr>\n",
        html_escape(pad_words(p)), over ? " over" : "", p + 1, fixed(high, 1), fixed(limit, 0)));
  }
  add("</table>\n");
  add(
      fmt::format("<p>Force holds: <strong data-key=\"force-holds\">{}</strong> ({:.1f} s in all); "
                  "abandoned movements: <strong data-key=\"abandoned\">{}</strong>.</p>\n",
                  c.force_holds, c.force_hold_s, c.abandoned_movements));
  if (svgs.count("forces"))
    add("<figure>" + svgs["forces"] +
        "<figcaption>Measured pad forces against the lowest pad limit in force (dashed). Shaded: "
        "force holds.</figcaption></figure>\n");
  add("<h3>Identified stiffness</h3>\n");
  if (c.identified_stiffness.is_null()) {
    add("<p class=\"note\" data-key=\"stiffness\">Not identified in this session (this dorsa's "
        "supervisor recorded none).</p>\n");
  } else if (c.identified_stiffness.is_object()) {
    add("<table id=\"stiffness\"><tr><th>Axis</th><th class=\"num\">Stiffness "
        "(N&middot;m/&deg;)</th><th class=\"num\">Damping (N&middot;m&middot;s/&deg;)</th>"
        "<th>Note</th></tr>\n");
    for (const IdentifiedAxis& a : identified_axes(c.identified_stiffness))
      add(
          fmt::format("<tr><td>{}</td><td class=\"num\" data-key=\"stiffness-{}\">{}</td><td "
                      "class=\"num\">{}</td><td>{}</td></tr>\n",
                      html_escape(axis_words(a.name)), a.name, fixed(a.stiffness_N_m_per_deg, 3),
                      fixed(a.damping_N_m_s_per_deg, 4), html_escape(a.reason)));
    add("</table>\n<p class=\"note\">Identified from the session's own motion and pad forces "
        "(eq. 5 of the paper); an axis the therapy did not move far enough has no figure.</p>\n");
  } else {
    add("<p data-key=\"stiffness\">" + html_escape(c.identified_stiffness.dump()) + "</p>\n");
  }
  add("</section>\n");

  // Events.
  add("<section>\n<h2>What happened</h2>\n");
  if (c.events.empty()) {
    add("<p>The therapy ran without a pause, force hold or stop.</p>\n");
  } else {
    add("<table id=\"events\"><tr><th class=\"num\">Time (s)</th><th>Event</th></tr>\n");
    for (const ClinicalEvent& e : c.events)
      add(fmt::format("<tr><td class=\"num\">{:.1f}</td><td>{}</td></tr>\n", e.t_s,
                      html_escape(e.words)));
    add("</table>\n");
  }
  add("</section>\n");

  // The engineer's section.
  add("<section class=\"engineer\">\n<h2>For the engineer: tracking</h2>\n");
  add(
      fmt::format("<p>Settled window: t &ge; {:g} s in mode run ({} of {} samples). Controller "
                  "<code>{}</code>, seed {}, script sha256 <code>{:.16}</code>.</p>\n",
                  x.options.settle_s, x.settled_samples, x.samples, html_escape(m.controller),
                  m.seed ? std::to_string(*m.seed) : "-", html_escape(m.script_sha256)));
  add("<table id=\"tracking\"><tr><th>Figure</th><th class=\"num\">Value</th></tr>\n");
  add(fmt::format(
      "<tr><td>RMS error (joints)</td><td class=\"num\" data-key=\"rms\">{} &deg;</td></tr>\n",
      fixed(x.rms_error_deg, 3)));
  add(fmt::format(
      "<tr><td>Max |error|{}</td><td class=\"num\" data-key=\"max\">{} &deg;</td></tr>\n",
      x.max_abs_error_joint ? " (" + html_escape(*x.max_abs_error_joint) + ")" : "",
      fixed(x.max_abs_error_deg, 3)));
  add(
      fmt::format("<tr><td>Eq. 31 max, settled (deg&sup2; + (deg/s)&sup2;)</td><td class=\"num\" "
                  "data-key=\"eq31\">{}</td></tr>\n",
                  fixed(x.mse_eq31_max_settled, 4)));
  add(fmt::format("<tr><td>Time to the {:g}&deg; band</td><td class=\"num\">{}</td></tr>\n",
                  x.options.band_deg,
                  x.convergence_time_s ? fmt::format("{:.2f} s", *x.convergence_time_s) : "never"));
  add(fmt::format("<tr><td>Max error norm</td><td class=\"num\">{} &deg;</td></tr>\n",
                  fixed(x.error_norm_max_settled_deg, 3)));
  add(fmt::format(
      "<tr><td>Largest hold chattering (peak to peak)</td><td class=\"num\">{} &deg;</td></tr>\n",
      fixed(x.hold_peak_to_peak_max_deg, 3)));
  add("</table>\n<p class=\"note\">Eq. 31 is the paper's instantaneous squared norm of the "
      "46-dimensional error state (&delta;<sub>a</sub>&sup2; + &delta;<sub>b</sub>&sup2; summed "
      "over the 23 joints): neither a mean nor averaged over time; the RMS and max in degrees are "
      "the standard figures beside it (docs/sessions.md).</p>\n");
  add("<table id=\"joints\"><tr><th>Joint</th><th class=\"num\">RMS (&deg;)</th><th class=\"num\">"
      "Max (&deg;)</th><th class=\"num\">RMS vel. (&deg;/s)</th><th class=\"num\">Hold p-p "
      "(&deg;)</th></tr>\n");
  for (const JointMetrics& j : x.joints)
    add(
        fmt::format("<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td "
                    "class=\"num\">{}</td><td class=\"num\">{}</td></tr>\n",
                    html_escape(j.name), fixed(j.rms_error_deg, 3), fixed(j.max_abs_error_deg, 3),
                    fixed(j.rms_velocity_error_deg_s, 3), fixed(j.hold_peak_to_peak_deg, 3)));
  add("</table>\n</section>\n");
  add(fmt::format(
      "<footer>Dorsa {} &middot; session {} &middot; {} samples recorded, {} dropped"
      "</footer>\n",
      html_escape(options.software_version), html_escape(session.folder().filename().string()),
      x.samples, report["dropped_records"].get<std::uint64_t>()));
  html = page(fmt::format("{} — {} — {}", patient.name.empty() ? patient.id : patient.name,
                          m.therapy, m.start_utc),
              b);
  return Status::success();
}

json progress_json(const PatientDisplay& patient, const std::vector<ProgressEntry>& rows) {
  json sessions = json::array();
  for (const ProgressEntry& r : rows) {
    json e{{"session", r.session}, {"start_utc", r.start_utc}};
    if (!r.problem.empty()) {
      e["damaged"] = r.problem;
    } else {
      e.update({{"therapy", r.therapy},
                {"outcome", r.outcome},
                {"duration_s", r.duration_s ? json(*r.duration_s) : json(nullptr)},
                {"force_holds", r.force_holds},
                {"abandoned_movements", r.abandoned},
                {"identified_stiffness", r.identified_stiffness},
                {"rms_error_deg", r.rms_error_deg ? json(*r.rms_error_deg) : json(nullptr)},
                {"max_abs_error_deg",
                 r.max_abs_error_deg ? json(*r.max_abs_error_deg) : json(nullptr)}});
      if (r.range) e.update(range_json(*r.range));
    }
    sessions.push_back(std::move(e));
  }
  return json{{"patient", patient.id},
              {"name", patient.name.empty() ? json(nullptr) : json(patient.name)},
              {"sessions", sessions}};
}

std::string progress_text(const PatientDisplay& patient, const std::vector<ProgressEntry>& rows) {
  std::string out = fmt::format("Progress of {}{}: {} sessions\n\n", patient.id,
                                patient.name.empty() ? "" : " (" + patient.name + ")", rows.size());
  out += fmt::format(
      "{:<24} {:<14} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7} {:>5} {:>5} {:>7}\n",
      "start (UTC)", "outcome", "min", "flex", "ext", "sfL", "sfR", "rotL", "rotR", "maxF N",
      "holds", "aband", "RMS deg");
  for (const ProgressEntry& r : rows) {
    if (!r.problem.empty()) {
      out += fmt::format("{:<24} DAMAGED: {}\n", r.start_utc, r.problem);
      continue;
    }
    std::string dirs;
    for (std::size_t d = 0; d < kDirectionCount; ++d)
      dirs += fmt::format(" {:>6}", r.range && r.range->reached_known()
                                        ? fixed(r.range->directions[d].achieved_deg, 1)
                                        : "n/a");
    out += fmt::format("{:<24} {:<14} {:>7}{} {:>7} {:>5} {:>5} {:>7}\n", r.start_utc, r.outcome,
                       r.duration_s ? fmt::format("{:.1f}", *r.duration_s / 60.0) : "n/a", dirs,
                       r.range ? fixed(r.range->max_force_N, 1) : "n/a", r.force_holds, r.abandoned,
                       fixed(r.rms_error_deg, 3));
  }
  out +=
      "\nRange reached per direction (deg): by the patient's trunk in simulation, by the "
      "orthosis's column as its sensors measured it on the orthosis; sessions that did not "
      "complete are listed with their outcome.\n";
  return out;
}

Status progress_html(const PatientDisplay& patient, const std::vector<ProgressEntry>& rows,
                     const RenderOptions& options, std::string& html) {
  Plotter plot;
  if (Status st = plot.open(); !st.ok()) return st;
  // x: the session's number; tics: its date. Sessions that did not complete get open red marks.
  std::string rows_done, rows_other, tics;
  std::size_t n = 0;
  for (const ProgressEntry& r : rows) {
    ++n;
    if (!r.problem.empty()) continue;
    std::string line = std::to_string(n);
    for (std::size_t d = 0; d < kDirectionCount; ++d)
      line += " " + (r.range && r.range->reached_known() && r.range->directions[d].achieved_deg
                         ? datum(*r.range->directions[d].achieved_deg)
                         : std::string{"?"});
    line += " " + (r.range && r.range->max_force_N ? datum(*r.range->max_force_N) : "?");
    line += " " + (r.rms_error_deg ? datum(*r.rms_error_deg) : "?");
    line += " " + std::to_string(r.force_holds) + " " + std::to_string(r.abandoned) + "\n";
    (r.outcome == outcome_name(Outcome::completed) ? rows_done : rows_other) += line;
    tics +=
        fmt::format("{}{} {}", tics.empty() ? "" : ", ", gp_string(r.start_utc.substr(0, 10)), n);
  }
  const std::string placeholder = "0 ? ? ? ? ? ? ? ? 0 0\n";
  const std::string done = plot.data("done", rows_done.empty() ? placeholder : rows_done);
  const std::string other = plot.data("other", rows_other.empty() ? placeholder : rows_other);
  const std::string x_axis = fmt::format(
      "set xrange [0.5:{}]\nset xtics ({}) rotate by -35 font \",9\"\nset xlabel \"session\"\n",
      n + 0.5, tics);
  if (n > 0) {
    std::string body =
        x_axis +
        "set ylabel \"range reached (deg)\"\nset yrange [0:*]\nset key outside right top\nplot ";
    constexpr std::array<std::string_view, kDirectionCount> names{
        "flexion", "extension", "side flexion L", "side flexion R", "rotation L", "rotation R"};
    // Only the directions some session planned or reached beyond sensor noise (the thresholds of
    // the text report): a line at 0 for a movement never asked of the patient says nothing.
    std::vector<std::size_t> shown;
    for (std::size_t d = 0; d < kDirectionCount; ++d) {
      bool used = false;
      for (const ProgressEntry& r : rows) {
        if (!r.problem.empty() || !r.range) continue;
        const DirectionRange& dr = r.range->directions[d];
        used = used || (dr.planned_deg && *dr.planned_deg >= 0.05) ||
               (r.range->reached_known() && dr.achieved_deg && *dr.achieved_deg >= 0.5);
      }
      if (used) shown.push_back(d);
    }
    if (shown.empty()) shown.push_back(0);
    for (std::size_t i = 0; i < shown.size(); ++i)
      body +=
          fmt::format("{}{} using 1:{} with linespoints lt {} pt 7 ps 0.8 title {}", i ? ", " : "",
                      done, 2 + shown[i], 1 + shown[i], gp_string(names[shown[i]]));
    for (std::size_t i = 0; i < shown.size(); ++i)
      body += fmt::format(", {} using 1:{} with points pt 6 ps 1.4 lc rgb \"#b3261e\" {}", other,
                          2 + shown[i], i == 0 ? "title \"not completed\"" : "notitle");
    plot.figure("range", 900, 340, body + "\n");
    plot.figure(
        "force", 900, 260,
        x_axis + "set ylabel \"max pad force (N)\"\nset yrange [0:*]\n" +
            fmt::format(
                "plot {} using 1:8 with linespoints lt 4 pt 7 title \"completed\", "
                "{} using 1:8 with points pt 6 ps 1.4 lc rgb \"#b3261e\" title \"not completed\"\n",
                done, other));
    plot.figure(
        "tracking", 900, 260,
        x_axis + "set ylabel \"RMS tracking error (deg)\"\nset yrange [0:*]\n" +
            fmt::format(
                "plot {} using 1:9 with linespoints lt 1 pt 7 title \"completed\", "
                "{} using 1:9 with points pt 6 ps 1.4 lc rgb \"#b3261e\" title \"not completed\"\n",
                done, other));
  }
  std::map<std::string, std::string> svgs;
  if (Status st = plot.run(options, svgs); !st.ok()) return st;

  std::string b = "<header><h1>Progress report</h1>\n";
  b += fmt::format("<p class=\"sub\" data-key=\"patient\">{} &middot; {} sessions</p></header>\n",
                   patient_words(patient), rows.size());
  b += "<section><h2>Sessions</h2>\n<table id=\"progress\"><tr><th>Date (UTC)</th><th>Therapy</th>"
       "<th>Outcome</th>";
  constexpr std::array<std::string_view, kDirectionCount> heads{"Flex.",  "Ext.",   "Side L",
                                                                "Side R", "Rot. L", "Rot. R"};
  for (const auto h : heads)
    b += fmt::format("<th class=\"num\">{} (&deg;)</th>", h);
  b += "<th class=\"num\">Max force (N)</th><th class=\"num\">Force holds</th><th class=\"num\">"
       "Abandoned</th><th>Stiffness</th><th class=\"num\">RMS error (&deg;)</th></tr>\n";
  std::size_t k = 0;
  for (const ProgressEntry& r : rows) {
    ++k;
    if (!r.problem.empty()) {
      b += fmt::format("<tr><td>{}</td><td colspan=\"14\" class=\"over\">damaged: {}</td></tr>\n",
                       html_escape(r.start_utc), html_escape(r.problem));
      continue;
    }
    const bool completed = r.outcome == outcome_name(Outcome::completed);
    b += fmt::format(
        "<tr data-session=\"{}\"><td>{}</td><td>{}</td><td class=\"{}\" "
        "data-key=\"outcome-{}\">{}</td>",
        html_escape(r.session), html_escape(r.start_utc), html_escape(r.therapy),
        completed ? "" : "over", k, html_escape(r.outcome));
    for (std::size_t d = 0; d < kDirectionCount; ++d)
      b += fmt::format("<td class=\"num\" data-key=\"reached-{}-{}\">{}</td>", k,
                       r.range ? r.range->directions[d].name : "",
                       r.range && r.range->reached_known()
                           ? fixed(r.range->directions[d].achieved_deg, 1)
                           : "n/a");
    b += fmt::format(
        "<td class=\"num\" data-key=\"force-{}\">{}</td><td class=\"num\">{}</td><td "
        "class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td></tr>\n",
        k, r.range ? fixed(r.range->max_force_N, 1) : "n/a", r.force_holds, r.abandoned,
        html_escape(stiffness_words(r.identified_stiffness)), fixed(r.rms_error_deg, 3));
  }
  b += "</table>\n<p class=\"note\">Range: the farthest the patient's trunk went each way in "
       "simulation, or the orthosis's column as its sensors measured it on the orthosis (n/a where "
       "neither was recorded). Sessions that did not complete are shown with their "
       "outcome in red, not dropped.</p></section>\n";
  if (svgs.count("range"))
    b += "<section><h2>Trends</h2><figure>" + svgs["range"] +
         "<figcaption>Range reached per direction, session by session.</figcaption></figure>"
         "<figure>" +
         svgs["force"] +
         "<figcaption>Highest pad force.</figcaption></figure>"
         "<figure>" +
         svgs["tracking"] +
         "<figcaption>RMS tracking error of the joints (settled "
         "window).</figcaption></figure></section>\n";
  b += fmt::format("<footer>Dorsa {}</footer>\n", html_escape(options.software_version));
  html = page("Progress — " + (patient.name.empty() ? patient.id : patient.name), b);
  return Status::success();
}

Status html_to_pdf(const fs::path& html_file, const fs::path& pdf, const RenderOptions& options) {
  TempFolder profile;
  if (Status s = TempFolder::create("dorsa-chromium", profile); !s.ok()) return s;
  const fs::path absolute_html = fs::absolute(html_file);
  const fs::path absolute_pdf = fs::absolute(pdf);
  ChildResult child;
  const Status s = run_child(
      {options.chromium, "--headless", "--no-sandbox", "--disable-gpu",
       "--disable-background-networking", "--disable-component-update", "--disable-sync",
       "--no-first-run", "--no-pdf-header-footer", "--user-data-dir=" + profile.path().string(),
       "--print-to-pdf=" + absolute_pdf.string(), "file://" + absolute_html.string()},
      profile.path(), options.limit, child);
  if (!s.ok())
    return Status::failure("the PDF could not be printed: " + s.error +
                           " (headless Chromium comes with Debian's chromium package)");
  std::error_code ec;
  if (!fs::exists(absolute_pdf, ec) || fs::file_size(absolute_pdf, ec) == 0)
    return Status::failure("chromium wrote no PDF: " + child.output);
  fs::permissions(absolute_pdf, fs::perms::owner_read | fs::perms::owner_write,
                  fs::perm_options::replace, ec);
  return Status::success();
}

}  // namespace dorsa::sessions
