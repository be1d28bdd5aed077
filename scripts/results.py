#!/usr/bin/env python3
"""Runs the results matrix of docs/results.md and writes it (called by scripts/results.sh).

Every figure in the document is what `dorsa report --json` says of a session that `dorsa run`
recorded in this run; the checks of the targets are computed from them. Nothing is typed in by
hand but the header's explanations and the paper's own figures.
"""

import argparse
import ast
import concurrent.futures
import datetime
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

CONTROLLERS = ["twisting", "twisting-implicit", "twisting-kalman", "twisting-dob",
               "twisting-dob-implicit", "twisting-paper", "twisting-paper-implicit", "pd", "linear"]
BODIES = ["none", "soft", "medium", "firm", "volunteer1", "volunteer2", "volunteer3"]
THERAPIES = ["examples/torso-rotation.dorsa", "examples/flexion-program.dorsa"]
SEEDS = [1, 2]
VOLUNTEERS = {"volunteer1", "volunteer2", "volunteer3"}

# The issue's targets and the paper's figures (§3).
TARGET_MAX_ERROR_DEG = 0.5
DEFAULT_FORCE_LIMIT_N = 50.0  # dsl/plan/pads.hpp kDefaultForceLimit_N
IMPLICIT_CHATTER_RATIO = 0.5
CLEARLY_BETTER_RATIO = 0.8  # "clearly better": at most 80 % of PD's error
PAPER_DITHER_DEG = 0.5  # Fig. 12
PAPER_NORM_AMPLITUDE_DEG = 0.2  # Fig. 13
PAPER_VELOCITY_ERROR_DEG_S = 1.0  # Fig. 9, "after 4 s"
PAPER_CONVERGENCE_S = 20.0  # §3.2, the device
PAPER_MSE_DEG = 0.4  # Fig. 20
# Issue 9's targets: the velocity estimate, the settled error on the truth, PD's ratio, the
# implicit pair where the sliding mode does the work.
TARGET_VELOCITY_RMS_DEG_S = 0.5
TARGET_TRUE_MAX_ERROR_DEG = 0.25
PD_WORSE_RATIO = 2.0
SLIDING_PAIR = ("twisting-dob-implicit", "twisting-dob")
# The parts of the law, as dsl/plan/control_term.hpp kControlTerms names them.
TERMS = ["model", "linear", "integral", "sliding", "observer"]

# An outcome's rank when the worst over seeds is taken.
OUTCOME_RANK = {"completed": 0, "stopped": 1, "interrupted": 2, "safety_stop": 3, "fault": 4,
                "link_lost": 5, "refused": 6, "failed": 7, "error": 8}
# dorsa run: completed, stopped, safety stop, fault, link lost, refused — all results
RESULT_EXITS = {0, 3, 4, 5, 6, 7}

# The `dorsa report --json` this script reads (sessions/report_keys.hpp, kReportSchemaVersion).
# Its keys are found in this file's own code (report_reads below); tests/sessions/
# report_keys_test.cpp runs --check-report on a real report of the build, with the build's
# outcomes and event kinds, so that a renamed key fails a test rather than empties a table.
REPORT_SCHEMA_VERSION = 1
# Reads through variables that the scan cannot follow: (key, …), 0 for a list's elements.
INDIRECT_READS = [("end_reason", "t_s"), ("end_reason", "message"),
                  ("trunk_vs_plan", 0, "max_abs_deg")]
# The fault-injection runs: each kind once, at 2 s (in the first movement, at speed).
FAULT_THERAPY = "examples/flexion-program.dorsa"
FAULTS = [("sensor-dropout@2", "medium"), ("sensor-stuck@2:alpha1", "medium"),
          ("sensor-noise@2:theta12", "medium"), ("motor-fail@2:alpha2", "medium"),
          ("spasm@2:flexion", "volunteer1"), ("pad-off@2:shoulder_left", "medium")]


@dataclass(frozen=True)
class Job:
    therapy: str
    controller: str
    body: str
    seed: int
    guarding: bool  # volunteers guard (the default); False: --no-guarding
    fault: str = ""  # --fault KIND@SECONDS[:TARGET]; fault runs are reported apart


@dataclass
class Run:
    job: Job
    exit_code: int
    wall_s: float
    report: dict = field(default_factory=dict)
    error: str = ""

    @property
    def outcome(self):
        return self.report.get("outcome", "error") if not self.error else "error"


# ----------------------------------------------------------------------------------- running

def run_job(dorsa, models, job, sessions_root, keep):
    folder = Path(sessions_root) / (f"{Path(job.therapy).stem}-{job.controller}-{job.body}-"
                                    f"s{job.seed}{'-guarding' if job.guarding else ''}"
                                    f"{'-' + re.sub(r'[^a-z0-9]+', '-', job.fault) if job.fault else ''}")
    command = [dorsa] + (["--models", models] if models else []) + [
        "run", job.therapy, "--sim", "--body", job.body, "--controller", job.controller,
        "--seed", str(job.seed), "--sessions", str(folder)]
    if not job.guarding:
        command.append("--no-guarding")
    if job.body == "none":
        command.append("--free-orthosis")  # nothing to attach: the engineer's option
    if job.fault:
        command += ["--fault", job.fault]
    start = time.monotonic()
    done = subprocess.run(command, capture_output=True, text=True, cwd=REPO)
    wall_s = time.monotonic() - start
    lines = done.stdout.strip().splitlines()
    if done.returncode not in RESULT_EXITS or not lines:
        why = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return Run(job, done.returncode, wall_s, error=f"exit {done.returncode}: {why}")
    session = lines[-1]
    report = subprocess.run([dorsa, "report", session, "--json"], capture_output=True, text=True,
                            cwd=REPO)
    if report.returncode != 0:
        why = (report.stderr.strip().splitlines() or ["no output"])[-1]
        return Run(job, done.returncode, wall_s, error=f"report exit {report.returncode}: {why}")
    parsed = json.loads(report.stdout)
    if parsed.get("schema_version") != REPORT_SCHEMA_VERSION:
        return Run(job, done.returncode, wall_s,
                   error=f"report schema_version {parsed.get('schema_version')}, this script "
                         f"reads {REPORT_SCHEMA_VERSION}: update scripts/results.py")
    run = Run(job, done.returncode, wall_s, report=parsed)
    if not keep:
        shutil.rmtree(folder, ignore_errors=True)  # 15–20 MB of telemetry a session
    return run


def run_matrix(args, jobs):
    sessions_root = args.keep_sessions or tempfile.mkdtemp(prefix="dorsa-results-")
    Path(sessions_root).mkdir(parents=True, exist_ok=True)
    runs = []
    try:
        # Longest first (the flexion program, then the torso rotation) packs the workers best.
        ordered = sorted(jobs, key=lambda j: (j.therapy != THERAPIES[1], j.guarding))
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futures = [pool.submit(run_job, args.dorsa, args.models, job, sessions_root,
                                   bool(args.keep_sessions)) for job in ordered]
            for n, future in enumerate(concurrent.futures.as_completed(futures), 1):
                run = future.result()
                runs.append(run)
                j = run.job
                print(f"[{n}/{len(jobs)}] {Path(j.therapy).stem} {j.controller} {j.body} seed "
                      f"{j.seed}{' guarding' if j.guarding else ''}: "
                      f"{run.error or run.outcome} ({run.wall_s:.1f} s)", file=sys.stderr,
                      flush=True)
    finally:
        if not args.keep_sessions:
            shutil.rmtree(sessions_root, ignore_errors=True)
    return runs


# ------------------------------------------------------------------------------- aggregating

def worst(values, larger_is_worse=True):
    """The worst of the seeds' values; None (a figure that does not exist) is skipped."""
    present = [v for v in values if v is not None]
    if not present:
        return None
    return max(present) if larger_is_worse else min(present)


def max_or_none(values):
    present = [v for v in values if v is not None]
    return max(present) if present else None


def figures(report):
    """The figures of one session that the tables show, by name."""
    trunk = [a.get("max_abs_deg") for a in report.get("trunk_vs_plan") or []]
    return {
        "max_error": report.get("max_abs_error_deg"),
        "rms_error": report.get("rms_error_deg"),
        "convergence": report.get("convergence_time_s"),
        "band_share": report.get("band_share_settled"),
        "vel_rms": report.get("velocity_estimate_rms_deg_s"),
        "vel_max": report.get("velocity_estimate_max_deg_s"),
        "hold_pp": report.get("hold_peak_to_peak_max_deg"),
        "hold_norm": report.get("hold_norm_amplitude_max_deg"),
        "hold_true_pp": report.get("hold_true_peak_to_peak_max_deg"),
        "hold_true_norm": report.get("hold_true_norm_amplitude_max_deg"),
        "pad": max_or_none(report.get("max_pad_force_N") or []),
        "pad_true": max_or_none(report.get("max_true_pad_force_N") or []),
        "pad_tared": max_or_none(report.get("max_interaction_force_N") or []),
        "trunk": max_or_none(trunk),
        "error_norm": report.get("error_norm_max_settled_deg"),
        "eq31": report.get("mse_eq31_max_settled"),
        "pauses": report.get("pauses"),
        "paused_s": report.get("paused_s"),
        "force_holds": (report.get("event_counts") or {}).get("force_hold", 0),
        "true_max": report.get("true_max_abs_error_deg"),
        "true_rms": report.get("true_rms_error_deg"),
        **{f"share_{t}": (report.get("term_shares") or {}).get(t) for t in TERMS},
    }


@dataclass
class Cell:
    """One therapy × controller × body over its seeds: each figure the worst of the seeds."""
    runs: list

    def fig(self, name):
        values = [figures(r.report)[name] for r in self.runs if not r.error]
        if name == "band_share":
            return worst(values, larger_is_worse=False)
        if name == "convergence" and any(r.report.get("convergence_time_s") is None
                                         and r.report.get("settled_samples") for r in self.runs
                                         if not r.error):
            return None  # some seed never reached the band: that is the worst
        return worst(values)

    def worst_run(self, name):
        """The run whose figure is the worst (for naming its joint and seed)."""
        present = [r for r in self.runs if not r.error and figures(r.report)[name] is not None]
        return max(present, key=lambda r: figures(r.report)[name]) if present else None

    @property
    def outcome(self):
        return max((r.outcome for r in self.runs), key=lambda o: OUTCOME_RANK.get(o, len(OUTCOME_RANK)))

    @property
    def completed(self):
        return all(r.outcome == "completed" for r in self.runs)

    def outcome_text(self, why=False):
        """"completed", or how many seeds completed and when the others stopped (why: and the
        reason the event log gives)."""
        if self.completed:
            return "completed"
        parts = []
        for r in sorted(self.runs, key=lambda r: r.job.seed):
            if r.outcome == "completed":
                continue
            if r.error:
                parts.append(f"seed {r.job.seed}: {r.error}")
                continue
            reason = r.report.get("end_reason") or {}
            at = reason.get("t_s")
            parts.append(f"seed {r.job.seed}: {r.outcome}"
                         + (f" at {at:.1f} s" if isinstance(at, (int, float)) else "")
                         + (f" ({reason['message']})" if why and reason.get("message") else ""))
        ok = sum(r.outcome == "completed" for r in self.runs)
        return f"**{ok}/{len(self.runs)} completed**; " + "; ".join(parts)


def group(runs):
    cells = {}
    for run in runs:
        j = run.job
        if j.fault:
            continue  # reported in their own section
        cells.setdefault((j.therapy, j.controller, j.body, j.guarding), []).append(run)
    return {key: Cell(sorted(value, key=lambda r: r.job.seed)) for key, value in cells.items()}


# -------------------------------------------------------------------------------- formatting

def fmt(value, decimals):
    return "n/a" if value is None else f"{value:.{decimals}f}"


def fmt_g(value, digits=4):
    return "n/a" if value is None else f"{value:.{digits}g}"


def fmt_ratio(value):
    return "n/a" if value is None else f"{value:.2f}"


def md_row(cells):
    return "| " + " | ".join(str(c) for c in cells) + " |"


MAIN_COLUMNS = [
    "controller", "body", "outcome", "max err (deg)", "RMS err (deg)", "t to 0.25° (s)",
    "in band (%)", "vel-est RMS (deg/s)", "vel-est max (deg/s)", "hold p-p meas (deg)",
    "hold norm amp meas (deg)", "hold p-p true (deg)", "hold norm amp true (deg)",
    "pad max meas / true (N)", "trunk vs plan max (deg)", "err norm max (deg)",
    "eq. 31 max (deg² + (deg/s)²)", "true max / RMS err (deg)",
    "term shares model / linear / integral / sliding / observer (%)"]


def main_row(cell, controller, body):
    worst_error = cell.worst_run("max_error")
    joint = worst_error.report.get("max_abs_error_joint") if worst_error else None
    max_error = fmt(cell.fig("max_error"), 3) + (f" ({joint})" if joint else "")
    convergence = cell.fig("convergence")
    share = cell.fig("band_share")
    settled = [r for r in cell.runs if not r.error and r.report.get("settled_samples")]
    return md_row([
        f"`{controller}`", body, cell.outcome_text(), max_error, fmt(cell.fig("rms_error"), 3),
        fmt(convergence, 2) if convergence is not None or not settled else "never",
        fmt(None if share is None else 100.0 * share, 1), fmt(cell.fig("vel_rms"), 2),
        fmt(cell.fig("vel_max"), 2), fmt(cell.fig("hold_pp"), 3), fmt(cell.fig("hold_norm"), 3),
        fmt(cell.fig("hold_true_pp"), 3), fmt(cell.fig("hold_true_norm"), 3),
        f"{fmt(cell.fig('pad'), 1)} / {fmt(cell.fig('pad_true'), 1)}",
        "—" if body == "none" else fmt(cell.fig("trunk"), 2),
        fmt(cell.fig("error_norm"), 3), fmt_g(cell.fig("eq31")),
        f"{fmt(cell.fig('true_max'), 3)} / {fmt(cell.fig('true_rms'), 3)}",
        " / ".join(fmt(None if cell.fig(f"share_{t}") is None else 100 * cell.fig(f"share_{t}"), 0)
                   for t in TERMS)])


GUARD_COLUMNS = [
    "controller", "body", "seed", "outcome", "why it ended", "force holds", "paused (s)",
    "pad max meas / true (N)", "max err (deg)", "trunk vs plan max (deg)"]


def guard_row(run):
    f = figures(run.report) if not run.error else {}
    reason = run.report.get("end_reason") if not run.error else None
    why = run.error or (f"{reason['kind']} at {reason['t_s']:.1f} s: {reason['message']}"
                        if reason else "—")
    return md_row([
        f"`{run.job.controller}`", run.job.body, run.job.seed, run.outcome, why.replace("|", "/"),
        f.get("force_holds", "n/a"), fmt(f.get("paused_s"), 2),
        f"{fmt(f.get('pad'), 1)} / {fmt(f.get('pad_true'), 1)}", fmt(f.get("max_error"), 3),
        fmt(f.get("trunk"), 2)])


def adc_steps_deg(models):
    """Each joint's potentiometer count in degrees (models/sensors.toml), or {} if unreadable."""
    import tomllib
    try:
        with open(Path(models or REPO / "models") / "sensors.toml", "rb") as f:
            pot = tomllib.load(f)["potentiometer"]
        counts = 2 ** pot["adc_bits"]
        return {joint: pot["electrical_travel_deg"] / counts / turns
                for joint, turns in pot["turns_per_joint_turn"].items()}
    except (OSError, KeyError, ValueError, ZeroDivisionError):
        return {}


def verdict(ok):
    return "met" if ok else "**MISSED**"


# ------------------------------------------------------------------------------------ checks

def check_default(cells, therapies, bodies, default):
    """The default controller: ≤ 0.5° on every joint, every body, pads inside 50 N."""
    misses, worst_error, worst_pad, worst_pad_true = [], None, None, None
    for therapy, title in therapies:
        for body in bodies:
            cell = cells.get((therapy, default, body, False))
            if cell is None:
                continue
            e, p, pt = cell.fig("max_error"), cell.fig("pad"), cell.fig("pad_true")
            worst_error = max_or_none([worst_error, e])
            worst_pad = max_or_none([worst_pad, p])
            worst_pad_true = max_or_none([worst_pad_true, pt])
            why = []
            if not cell.completed:
                why.append(cell.outcome_text(why=True))
            if e is None:
                why.append("no settled window (stopped before it began)")
            elif e > TARGET_MAX_ERROR_DEG:
                run = cell.worst_run("max_error")
                where = (f" ({run.report.get('max_abs_error_joint')}, seed {run.job.seed})"
                         if run else "")
                why.append(f"max settled error {fmt(e, 3)}°{where}")
            if p is None or p > DEFAULT_FORCE_LIMIT_N:
                run = cell.worst_run("pad")
                why.append(f"measured pad force {fmt(p, 1)} N"
                           + (f" (seed {run.job.seed})" if run else ""))
            if why:
                misses.append(f"{title}, {body}: " + "; ".join(why))
    return misses, worst_error, worst_pad, worst_pad_true


def ratios(cells, therapies, bodies, a, b, name):
    """Per therapy and body, figure(a) / figure(b), with both the worst over seeds."""
    out = []
    for therapy, title in therapies:
        for body in bodies:
            ca, cb = cells.get((therapy, a, body, False)), cells.get((therapy, b, body, False))
            if ca is None or cb is None:
                continue
            va, vb = ca.fig(name), cb.fig(name)
            ratio = va / vb if va is not None and vb else None
            out.append((title, body, va, vb, ratio, (ca.completed, cb.completed)))
    return out


def comparison_table(groups, label_a, label_b):
    """One row per therapy and body; per figure: a's value, b's value, a / b.

    groups: [(figure label, rows of ratios())], every rows list in the same order."""
    header = ["therapy", "body"]
    for label, _ in groups:
        header += [f"{label}: {label_a}", label_b, "ratio"]
    lines = [md_row(header), md_row(["---"] * len(header))]
    for k, (title, body, *_rest) in enumerate(groups[0][1]):
        row = [title, body]
        complete = True
        for _, rows in groups:
            _, _, va, vb, ratio, done = rows[k]
            complete = complete and all(done)
            row += [fmt(va, 3), fmt(vb, 3), fmt_ratio(ratio)]
        if not complete:
            row[1] += " (a run stopped: partial)"
        lines.append(md_row(row))
    return lines


def value_range(values, decimals):
    present = [v for v in values if v is not None]
    if not present:
        return "n/a"
    low, high = fmt(min(present), decimals), fmt(max(present), decimals)
    return low if low == high else f"{low}–{high}"


def ratio_range(rows):
    return value_range([r[4] for r in rows], 2)


# ---------------------------------------------------------------------------------- document

HEADER = """\
# Results: the paper's figures and the issue's targets on the simulated orthosis

*Generated by `./scripts/results.sh` ({mode}) — do not edit by hand; regenerate after changing the
controllers, the gains or the plant. Every number below is what `dorsa report --json` said of a
session `dorsa run` recorded in this run; the verdicts are computed from them.*

| | |
|---|---|
| command | `{command}` |
| software | dorsa {version}, commit {commit} |
| date | {date} |
| machine | {cpu}, {nproc} cores (`nproc`), {system} |
| run | {n_runs} sessions, {jobs} in parallel, **{wall:.0f} s wall time** ({sim:.0f} simulated s; {rate:.0f} simulated s per wall s) |
| seeds | {seeds}: sensor noise, the plant's ±20 % mass and ±30 % friction perturbation against the controllers' nominal model, the volunteers' guarding |

**How to read the tables.** One row per controller and body; each figure is the **worst over the
seeds**, each taken on its own (so one row's figures may come from different seeds). Definitions in
[sessions.md](sessions.md#metrics):

- *max / RMS err*: |δ_a| = |measured − reference| over every joint in the **settled window**
  (t ≥ 5 s and the loop in mode run); the joint in brackets is where the max was. A stopped run's
  figures cover it up to the stop.
- *t to 0.25°*: the first time from which every joint stays inside §3.2's 0.25° band for 1 s. The
  simulated orthosis starts at rest on its reference, so this is usually 0; *in band* says for how
  much of the settled window the worst joint was inside the band.
- *vel-est*: the differentiator's velocity estimate against the plant's true velocity, settled
  window (the paper: below 1 deg/s after 4 s).
- *hold*: chattering in the holds, after each hold's first second: the largest joint
  peak-to-peak, and the amplitude (half the peak-to-peak) of the oscillation of the error's norm
  ‖δ_a‖ (the paper: < 0.5° dither, Fig. 12; < 0.2° in the norm, Fig. 13). *meas* on the measured
  angle, which cannot fall below the potentiometers' ADC steps (0.059–0.146° a count at the joints,
  [plant.md](plant.md#sensors-sensorstoml-engineplantsensor_chain)); *true* on the plant's true angle,
  which shows what the control law does.
- *pad max*: the largest pad force of the session, measured (the raw normal reading, the straps'
  preload included) / true (3-D magnitude, shear included). The safety section adds the tared
  interaction force with the three-axis cells' shear, which is what the supervisor limits.
- *trunk vs plan*: the volunteer's or dummy's real trunk posture against the planned one, largest
  axis: the pads compress, so tracking the joints is not moving the trunk.
- *err norm max*: max of ‖δ_a‖ = √Σ_j δ_a,j² in degrees. *eq. 31 max*: the paper's "MSE",
  Σ_j (δ_a,j² + δ_b,j²), an instantaneous squared norm that **adds deg² to (deg/s)²** (ERRATA); its
  velocity part dominates, so it is not comparable with a figure in degrees.

The volunteers run **without guarding** in the tracking tables (the issue's targets are for a
volunteer who is not guarding); what happens when they guard is in its own table.
"""


def document(args, runs, wall_s, therapies, bodies, controllers, seeds, default):
    cells = group(runs)
    version = subprocess.run([args.dorsa, "--version"], capture_output=True, text=True)
    commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no",
                            "--", "models", "engine", "app", "sessions", "dsl"],
                           capture_output=True, text=True).stdout
    changed = sorted({line[3:].split("/")[0] for line in dirty.splitlines() if len(line) > 3})
    if changed:
        commit += " with uncommitted changes in " + ", ".join(f"`{c}/`" for c in changed)
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    simulated = sum(r.report.get("duration_s", 0.0) for r in runs if not r.error)
    out = [HEADER.format(
        mode="quick smoke run: one therapy, one seed" if args.quick else "full run",
        command=command_line(),
        version=version.stdout.strip() or "?", commit=commit,
        date=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        cpu=cpu, nproc=os.cpu_count(), system=f"{platform.system()} {platform.release()}",
        n_runs=len(runs), jobs=args.jobs, wall=wall_s, sim=simulated,
        rate=simulated / wall_s if wall_s > 0 else 0.0,
        seeds=", ".join(str(s) for s in seeds))]

    errors = [r for r in runs if r.error]
    if errors:
        out.append("**Runs that produced no session (dorsa failed):** " + "; ".join(
            f"{Path(r.job.therapy).stem} {r.job.controller} {r.job.body} seed {r.job.seed}: "
            f"{r.error}" for r in errors) + "\n")
    summary_at, summary = len(out), []

    # The tracking tables.
    for therapy, title in therapies:
        lengths = {r.report.get("summary", {}).get("plan_time_s") for r in runs
                   if r.job.therapy == therapy and not r.error and r.outcome == "completed"}
        length = max_or_none(list(lengths))
        out.append(f"## {title}\n")
        out.append(f"`{therapy}`" + (f", {length:.0f} s" if length else "") +
                   f"; default controller `{default}`.\n")
        out.append(md_row(MAIN_COLUMNS))
        out.append(md_row(["---"] * len(MAIN_COLUMNS)))
        for controller in controllers:
            for body in bodies:
                cell = cells.get((therapy, controller, body, False))
                if cell:
                    out.append(main_row(cell, controller, body))
        out.append("")

    # The volunteers guarding.
    guarded = sorted((r for r in runs if r.job.guarding),
                     key=lambda r: (r.job.therapy, controllers.index(r.job.controller),
                                    r.job.body, r.job.seed))
    if guarded:
        out.append("## Volunteers guarding\n")
        out.append("The volunteers as they are by default: now and then they guard (episodes of "
                   "three times their resistance, [plant.md](plant.md#bodies-modelsbodies)); "
                   f"seed {seeds[0]}. The supervisor holds the therapy while a pad force exceeds "
                   "the therapy's limit (a *force hold*: mode paused, the references frozen) and "
                   "stops it when a pad force or a joint's tracking error passes its stop "
                   "threshold (the reason is in the table). Holding a force limit while they "
                   "guard is a later issue's; this is what happens now. *max err* is over the "
                   "settled window up to the end or the stop.\n")
        for therapy, title in therapies:
            rows = [r for r in guarded if r.job.therapy == therapy]
            if not rows:
                continue
            out.append(f"**{title}**\n")
            out.append(md_row(GUARD_COLUMNS))
            out.append(md_row(["---"] * len(GUARD_COLUMNS)))
            out.extend(guard_row(r) for r in rows)
            out.append("")
        completed = sum(r.outcome == "completed" for r in guarded)
        over = [r for r in guarded if not r.error and
                (figures(r.report)["pad"] or 0.0) > DEFAULT_FORCE_LIMIT_N]
        default_runs = [r for r in guarded if r.job.controller == default]
        out.append(f"{completed} of {len(guarded)} guarded runs completed "
                   f"({sum(r.outcome == 'completed' for r in default_runs)} of "
                   f"{len(default_runs)} with `{default}`); {len(over)} saw a measured pad force "
                   f"above {DEFAULT_FORCE_LIMIT_N:.0f} N.\n")

    # The targets.
    out.append("## The targets, checked\n")
    misses, worst_error, worst_pad, worst_pad_true = check_default(cells, therapies, bodies,
                                                                   default)
    n_default = sum(1 for key in cells if key[1] == default and not key[3])
    text = (f"**1. The default controller (`{default}`) within {TARGET_MAX_ERROR_DEG}° on every "
            f"joint with every body (volunteers not guarding), pad forces inside the default "
            f"{DEFAULT_FORCE_LIMIT_N:.0f} N** — {verdict(not misses)}. Worst max settled error "
            f"{fmt(worst_error, 3)}°, worst measured pad force {fmt(worst_pad, 1)} N (true 3-D "
            f"force {fmt(worst_pad_true, 1)} N).")
    if worst_pad_true is not None and worst_pad_true > DEFAULT_FORCE_LIMIT_N:
        text += (f" The true pad force, with the shear the sensors cannot see, exceeded "
                 f"{DEFAULT_FORCE_LIMIT_N:.0f} N.")
    out.append(text + "\n")
    summary.append(f"1. Default controller `{default}` ≤ {TARGET_MAX_ERROR_DEG}° and ≤ "
                   f"{DEFAULT_FORCE_LIMIT_N:.0f} N on every body — {verdict(not misses)}: worst "
                   f"max settled error {fmt(worst_error, 3)}°, worst measured pad force "
                   f"{fmt(worst_pad, 1)} N" + (f"; {len(misses)} of {n_default} therapy × body cells miss"
                                               if misses else "") + ".")
    if misses:
        out.append("Missed:\n")
        out.extend(f"- {m}" for m in misses)
        out.append("")

    # Target 2, on two pairs: the default, and the published scheme, whose switching term is what
    # moves the joints (so it is where the discretization's numerical chattering can show).
    pairs = [("twisting-implicit", "twisting", "the default"),
             ("twisting-paper-implicit", "twisting-paper", "the published scheme (eq. 30)")]
    pair_summaries = []
    for n, (implicit, explicit, label) in enumerate(
            [p for p in pairs if p[0] in controllers and p[1] in controllers]):
        true_pp = ratios(cells, therapies, bodies, implicit, explicit, "hold_true_pp")
        true_norm = ratios(cells, therapies, bodies, implicit, explicit, "hold_true_norm")
        meas_pp = ratios(cells, therapies, bodies, implicit, explicit, "hold_pp")
        meas_norm = ratios(cells, therapies, bodies, implicit, explicit, "hold_norm")
        judged = [r for r in true_pp + true_norm if r[4] is not None]
        ok = bool(judged) and all(r[4] <= IMPLICIT_CHATTER_RATIO for r in judged)
        over = [r for r in judged if r[4] > IMPLICIT_CHATTER_RATIO]
        unjudged = len({(r[0], r[1]) for r in true_pp if r[4] is None})
        heading = ("2. The implicit scheme at most half the explicit one's hold chattering, on "
                   "the true angle" if n == 0 else "2, continued")
        text = (f"**{heading}: {label}** — {verdict(ok)}. `{implicit}` / `{explicit}` on the "
                f"truth: joint peak-to-peak {ratio_range(true_pp)}, norm amplitude "
                f"{ratio_range(true_norm)} (target ≤ {IMPLICIT_CHATTER_RATIO})")
        text += (f"; above {IMPLICIT_CHATTER_RATIO} in {len(over)} of {len(judged)} comparisons."
                 if over else ".")
        if unjudged:
            text += (f" {unjudged} therapy × body cells have no figure: a run of the pair "
                     "stopped before its holds.")
        measured = [r[4] for r in meas_pp + meas_norm if r[4] is not None]
        alike = bool(measured) and all(0.8 <= x <= 1.25 for x in measured)
        text += (f" On the measured angle: peak-to-peak {ratio_range(meas_pp)}, norm amplitude "
                 f"{ratio_range(meas_norm)}" + (", alike" if alike else "") + ".")
        if n == 0:
            text += (" The measured figures are floored by the potentiometers' ADC: a joint "
                     "resting between two counts reads a whole count peak to peak whatever the "
                     "controller does, so the measured ratio understates any difference; the "
                     "true angle is what the target is about.")
        median = sorted(r[4] for r in judged)[len(judged) // 2] if judged else None
        if median is not None:
            text += f" Median ratio on the truth {median:.2f}."
        if median is not None and 0.8 <= median <= 1.25:
            text += (" On the truth too the two schemes are alike on the whole: "
                     "the dither left in the holds is not the sign terms' numerical chattering, "
                     "which the implicit discretization removes, but the sensor's quantization "
                     "and noise acting through the terms both schemes share — as the single-joint "
                     "studies of [control.md](control.md) found with the ADC in the loop.")
        out.append(text + "\n")
        pair_summaries.append(f"{verdict(ok)} for {label} (`{implicit}` / `{explicit}`: ratio "
                              f"{ratio_range(true_pp)} joint peak-to-peak, "
                              f"{ratio_range(true_norm)} norm amplitude)")
        out.extend(comparison_table([("true p-p (deg)", true_pp),
                                     ("true norm amplitude (deg)", true_norm),
                                     ("measured p-p (deg)", meas_pp)], implicit, explicit))
        out.append("")
    if pair_summaries:
        summary.append("2. Implicit ≤ ½ explicit hold chattering on the true angle — "
                       + "; ".join(pair_summaries) + ".")

    if "pd" in controllers and default in controllers:
        max_rows = ratios(cells, therapies, bodies, default, "pd", "max_error")
        rms_rows = ratios(cells, therapies, bodies, default, "pd", "rms_error")
        judged = [r for r in max_rows + rms_rows if r[4] is not None]
        # A cell counts against twisting when its figures are not clearly lower or when the
        # default controller's own run stopped (PD stopping where twisting completes is not).
        not_better = []
        for (t, b, _, _, x_max, done), (_, _, _, _, x_rms, _) in zip(max_rows, rms_rows):
            bad = [f"{label} {fmt_ratio(x)}" for label, x in (("max", x_max), ("RMS", x_rms))
                   if x is not None and x > CLEARLY_BETTER_RATIO]
            if x_max is None:
                bad.append("no settled figures to compare")
            if not done[0]:
                bad.append(f"`{default}` stopped")
            if bad:
                not_better.append(f"{t}, {b} ({', '.join(bad)})")
        ok = bool(judged) and not not_better
        text = (f"**3. Twisting clearly better than PD (Fig. 11)** — {verdict(ok)}, taken as: "
                f"the default controller's max and RMS settled errors at most "
                f"{CLEARLY_BETTER_RATIO:.0%} of PD's on every therapy and body. `{default}` / "
                f"`pd`: max error {ratio_range(max_rows)}, RMS error {ratio_range(rms_rows)}.")
        if not_better:
            text += " Not clearly better: " + "; ".join(not_better) + "."
            # Where the max does not separate them, say how close both are to the sensor's count.
            steps = adc_steps_deg(args.models)
            floor = []
            for (t, b, va, vb, x_max, _) in max_rows:
                if x_max is None or x_max <= CLEARLY_BETTER_RATIO:
                    continue
                therapy = next(k for k, title in therapies if title == t)
                runs_of = {c: cells[(therapy, c, b, False)].worst_run("max_error")
                           for c in (default, "pd")}
                joints = {c: r.report.get("max_abs_error_joint") if r else None
                          for c, r in runs_of.items()}
                if all(j in steps for j in joints.values()):
                    floor.append(f"{t}, {b}: `{default}` {fmt(va, 3)}° on {joints[default]} "
                                 f"({va / steps[joints[default]]:.1f} counts of "
                                 f"{steps[joints[default]]:.3f}°), `pd` {fmt(vb, 3)}° on "
                                 f"{joints['pd']} ({vb / steps[joints['pd']]:.1f} counts)")
            if floor:
                text += (" In the potentiometers' counts, where the max was: " + "; ".join(floor)
                         + f". A max of about two counts is the ADC's and its noise as much as "
                         f"`{default}`'s; the RMS error, which averages them out, is the figure "
                         "that separates the controllers there.")
        if "twisting-paper" in controllers:
            paper_rows = ratios(cells, therapies, bodies, "twisting-paper", "pd", "max_error")
            paper_cells = [c for key, c in cells.items()
                           if key[1] == "twisting-paper" and not key[3]]
            text += (f" The published scheme (`twisting-paper`, eq. 30 as printed) completed "
                     f"{sum(c.completed for c in paper_cells)} of {len(paper_cells)} therapy × "
                     f"body cells on every seed; its max error is {ratio_range(paper_rows)} "
                     f"times PD's.")
        out.append(text + "\n")
        summary.append(f"3. Twisting clearly better than PD — {verdict(ok)}: `{default}` / `pd` "
                       f"max error {ratio_range(max_rows)}, RMS error {ratio_range(rms_rows)}"
                       + (f"; not on {len(not_better)} of {len(max_rows)} cells" if not_better else "") + ".")
        out.extend(comparison_table([("max err (deg)", max_rows), ("RMS err (deg)", rms_rows)],
                                    default, "pd"))
        out.append("")

    # The paper's figures beside ours (the default controller).
    out.append(f"**4. The paper's figures beside ours** (`{default}`, every therapy and body, "
               "volunteers not guarding; each the range over the cells of the worst over seeds, "
               "stopped runs included up to their stop):\n")
    default_cells = [c for (t, ctl, b, g), c in cells.items() if ctl == default and not g]

    def span(name, decimals):
        values = [c.fig(name) for c in default_cells if c.fig(name) is not None]
        return value_range(values, decimals), max_or_none(values)

    conv_text, conv_max = span("convergence", 2)
    never = [c for c in default_cells if c.fig("convergence") is None]
    share_values = [c.fig("band_share") for c in default_cells if c.fig("band_share") is not None]
    vel_text, vel_max = span("vel_max", 2)
    vel_rms_text, vel_rms_max = span("vel_rms", 2)
    norm_text, norm_max = span("error_norm", 3)
    eq31_values = [c.fig("eq31") for c in default_cells if c.fig("eq31") is not None]
    pp_text, pp_max = span("hold_pp", 3)
    tpp_text, tpp_max = span("hold_true_pp", 3)
    na_text, na_max = span("hold_norm", 3)
    tna_text, tna_max = span("hold_true_norm", 3)

    def cmp(value, bound):
        if value is None:
            return "n/a"
        return "within" if value <= bound else "**beyond**"

    out.append(md_row(["figure", "paper", "ours", "verdict"]))
    out.append(md_row(["---"] * 4))
    out.append(md_row([
        "time to the 0.25° band", f"after {PAPER_CONVERGENCE_S:.0f} s on the device (§3.2; ~2 s in "
        "simulation)", f"{conv_text} s" + (f"; never on {len(never)} cells" if never else ""),
        ("not comparable: the simulated orthosis starts on its reference, with no initial error "
         "to converge from" if conv_max == 0.0 and not never else
         cmp(conv_max, PAPER_CONVERGENCE_S) if not never else "**never reached on some**")]))
    out.append(md_row([
        "share of the settled window inside 0.25°", "—",
        value_range([100 * v for v in share_values], 1) + " %", "—"]))
    out.append(md_row([
        "error norm ‖δ_a‖ max, settled", f"\"never grows beyond {PAPER_MSE_DEG} degrees\" "
        "(Fig. 20, on a volunteer)", f"{norm_text} deg", cmp(norm_max, PAPER_MSE_DEG)]))
    out.append(md_row([
        "eq. 31 max, settled", "plotted as degrees (Fig. 20)",
        (f"{fmt_g(min(eq31_values))}–{fmt_g(max(eq31_values))} deg² + (deg/s)²" if eq31_values
         else "n/a"), "not comparable: it adds (deg/s)² to deg², and the velocity part dominates"]))
    out.append(md_row([
        "velocity-estimate error, max after settling", f"< {PAPER_VELOCITY_ERROR_DEG_S:.0f} deg/s "
        "after 4 s (Fig. 9)", f"{vel_text} deg/s (RMS {vel_rms_text})",
        cmp(vel_max, PAPER_VELOCITY_ERROR_DEG_S) + " (max); RMS "
        + cmp(vel_rms_max, PAPER_VELOCITY_ERROR_DEG_S)]))
    out.append(md_row([
        "hold dither, joint peak-to-peak", f"< {PAPER_DITHER_DEG}° (Fig. 12)",
        f"measured {pp_text}°, true {tpp_text}°",
        f"measured {cmp(pp_max, PAPER_DITHER_DEG)}, true {cmp(tpp_max, PAPER_DITHER_DEG)}"]))
    out.append(md_row([
        "hold oscillation of the error norm, amplitude", f"< {PAPER_NORM_AMPLITUDE_DEG}° (Fig. 13)",
        f"measured {na_text}°, true {tna_text}°",
        f"measured {cmp(na_max, PAPER_NORM_AMPLITUDE_DEG)}, true "
        f"{cmp(tna_max, PAPER_NORM_AMPLITUDE_DEG)}"]))
    out.append("")
    summary.append(f"4. Beside the paper (`{default}`): error norm max {norm_text}° (paper: never "
                   f"beyond {PAPER_MSE_DEG}°), velocity-estimate error max {vel_text} deg/s "
                   f"(paper: < {PAPER_VELOCITY_ERROR_DEG_S:.0f}), hold dither true {tpp_text}° / "
                   f"measured {pp_text}° (paper: < {PAPER_DITHER_DEG}°), norm amplitude true "
                   f"{tna_text}° (paper: < {PAPER_NORM_AMPLITUDE_DEG}°).")
    summary.extend(issue9_checks(cells, therapies, bodies, controllers, default))
    out[summary_at:summary_at] = (["## Summary\n", "Computed from the tables below (details in "
                                   "[The targets, checked](#the-targets-checked)):\n"]
                                  + summary + [""])
    out.append("The paper's convergence and MSE figures come from the device with volunteers, its "
               "velocity and chattering figures from its simulation (§3.1); ours are all from the "
               "simulated orthosis with the bodies above.\n")
    out.extend(safety_section(runs, default))
    return "\n".join(out)


def issue9_checks(cells, therapies, bodies, controllers, default):
    """Issue 9's targets, one summary line each, computed from the cells run."""
    lines = []

    def cells_of(controller):
        return [(t, b, cells[(t, controller, b, False)]) for t, _ in therapies for b in bodies
                if (t, controller, b, False) in cells]

    # The velocity estimate of every estimator run: the worst RMS over therapies and bodies.
    parts = []
    for c in controllers:
        rms = [cell.fig("vel_rms") for _, _, cell in cells_of(c)]
        mx = [cell.fig("vel_max") for _, _, cell in cells_of(c)]
        if any(v is not None for v in rms):
            parts.append(f"`{c}` {fmt(max_or_none(rms), 2)} (max {fmt(max_or_none(mx), 1)})")
    best = min((max_or_none([cell.fig("vel_rms") for _, _, cell in cells_of(c)]) or 1e9, c)
               for c in controllers if cells_of(c))
    lines.append(f"5. Velocity estimate ≤ {TARGET_VELOCITY_RMS_DEG_S} deg/s RMS on every body — "
                 f"{verdict(best[0] <= TARGET_VELOCITY_RMS_DEG_S)} (best: `{best[1]}`); worst RMS "
                 f"per controller: " + ", ".join(parts) + ".")

    # The default's settled error on the truth, and PD at least twice as bad in max and RMS.
    true_max = [cell.fig("true_max") for _, _, cell in cells_of(default)]
    misses = [f"{Path(t).stem}/{b} {fmt(cell.fig('true_max'), 3)}°"
              for t, b, cell in cells_of(default)
              if cell.fig("true_max") is None or cell.fig("true_max") > TARGET_TRUE_MAX_ERROR_DEG]
    lines.append(f"6. Default `{default}` ≤ {TARGET_TRUE_MAX_ERROR_DEG}° true max settled error — "
                 f"{verdict(bool(true_max) and not misses)}: worst {fmt(max_or_none(true_max), 3)}°"
                 + (f"; over on {', '.join(misses)}" if misses else "") + ".")
    pd_misses, ratios_seen = [], []
    for t, b, cell in cells_of(default):
        pd = cells.get((t, "pd", b, False))
        if pd is None:
            continue
        for name in ("true_max", "true_rms"):
            a, p = cell.fig(name), pd.fig(name)
            if a and p:
                ratios_seen.append(p / a)
                if p / a < PD_WORSE_RATIO:
                    pd_misses.append(f"{Path(t).stem}/{b} {name} ×{p / a:.2f}")
    if ratios_seen:
        lines.append(f"7. PD ≥ {PD_WORSE_RATIO:g}× worse than `{default}` (true max and RMS) on "
                     f"every cell — {verdict(not pd_misses)}: PD / default "
                     f"{min(ratios_seen):.2f}–{max(ratios_seen):.2f}"
                     + (f"; short on {len(pd_misses)} of {len(ratios_seen)}" if pd_misses else "")
                     + ".")

    # The implicit form where the sliding mode does the work: ≤ ½ the explicit true hold dither.
    imp, exp = SLIDING_PAIR
    pair = [(cells[(t, imp, b, False)].fig("hold_true_pp"), cells[(t, exp, b, False)].fig(
        "hold_true_pp")) for t, _ in therapies for b in bodies
        if (t, imp, b, False) in cells and (t, exp, b, False) in cells]
    pair = [i / e for i, e in pair if i is not None and e]
    if pair:
        lines.append(f"8. `{imp}` ≤ ½ `{exp}`'s true hold peak-to-peak — "
                     f"{verdict(max(pair) <= IMPLICIT_CHATTER_RATIO)}: ratio "
                     f"{min(pair):.2f}–{max(pair):.2f}.")
    # What carries the command: the sliding terms' share per controller.
    shares = []
    for c in controllers:
        values = [cell.fig("share_sliding") for _, _, cell in cells_of(c)]
        values = [v for v in values if v is not None]
        if values:
            shares.append(f"`{c}` {100 * min(values):.0f}–{100 * max(values):.0f} %")
    if shares:
        lines.append("9. Share of the command carried by the sliding-mode terms (settled, mean "
                     "|duty|): " + ", ".join(shares) + ".")
    return lines
def safety_section(runs, default):
    """Forces against their limit per body; stop times per category; detection per fault."""
    out = ["## Safety: forces, stops and faults\n"]
    tracked = [r for r in runs if not r.error and not r.job.fault and r.job.controller == default]
    if tracked:
        out.append(f"**Worst measured pad force against the {DEFAULT_FORCE_LIMIT_N:.0f} N default "
                   f"limit** (`{default}`, every therapy and seed; the target is at most 10 % "
                   "over):\n")
        out.append("*worst pad*: raw reading (the straps' preload included) / tared interaction "
                   "force, normal and shear together where the cells read it: what the supervisor "
                   "limits, and what *over the limit* judges.\n")
        out.append(md_row(["body", "guarding", "worst pad raw / tared (N)", "over the limit",
                           "true (N)", "force holds", "outcomes"]))
        out.append(md_row(["---"] * 7))
        for body in BODIES:
            for guarding in (False, True):
                group_runs = [r for r in tracked if r.job.body == body and r.job.guarding == guarding]
                if not group_runs:
                    continue
                pads = [figures(r.report)["pad"] for r in group_runs]
                pads = [p for p in pads if p is not None]
                trues = [figures(r.report)["pad_true"] for r in group_runs]
                trues = [p for p in trues if p is not None]
                worst_pad = max(pads) if pads else None
                tared = [figures(r.report)["pad_tared"] for r in group_runs]
                tared = [p for p in tared if p is not None]
                worst_tared = max(tared) if tared else None
                judged = worst_tared if worst_tared is not None else worst_pad
                over = (100.0 * (judged - DEFAULT_FORCE_LIMIT_N) / DEFAULT_FORCE_LIMIT_N
                        if judged is not None else None)
                holds = sum(figures(r.report)["force_holds"] or 0 for r in group_runs)
                outcomes = sorted({r.outcome for r in group_runs})
                out.append(md_row([body, "yes" if guarding else "no",
                                   f"{fmt(worst_pad, 1)} / {fmt(worst_tared, 1)}",
                                   "n/a" if over is None else
                                   (f"{over:+.1f} %" + (" **beyond 10 %**" if over > 10 else "")),
                                   fmt(max(trues) if trues else None, 1), str(holds),
                                   ", ".join(outcomes)]))
        out.append("")
    faulted = [r for r in runs if r.job.fault]
    if faulted:
        out.append("**Injected faults** (`dorsa run … --fault`, fault at 2 s in the first "
                   f"movement of `{Path(FAULT_THERAPY).stem}`, seed {faulted[0].job.seed}): "
                   "detection time = when the supervisor decided minus when the fault struck; "
                   "power off = when the drive was cut, after the fault.\n")
        out.append(md_row(["fault", "body", "exit", "found by", "category", "detection (s)",
                           "power off (s)"]))
        out.append(md_row(["---"] * 7))
        stops = {}
        for r in sorted(faulted, key=lambda r: FAULTS.index((r.job.fault, r.job.body))):
            summary = r.report.get("summary", {}) if not r.error else {}
            at = float(r.job.fault.split("@")[1].split(":")[0])
            decided = summary.get("stop_decided_s")
            power = summary.get("power_off_s")
            category = summary.get("stop_category", "?")
            if decided is not None and power is not None:
                stops.setdefault(category, []).append(power - decided)
            out.append(md_row([f"`{r.job.fault}`", r.job.body, str(r.exit_code),
                               summary.get("stop_reason", r.error or "—"), category,
                               fmt(decided - at if decided is not None else None, 3),
                               fmt(power - at if power is not None else None, 3)]))
        out.append("")
        if stops:
            out.append("**Stop times per category** (decision to power off, over the fault runs): "
                       + "; ".join(f"{c}: {min(v):.2f}–{max(v):.2f} s" for c, v in
                                   sorted(stops.items())) + ".\n")
    return out


# -------------------------------------------------------------------------------------- main

def command_line():
    """The generator's command as a reader would type it (where files go left out)."""
    words, skip = ["./scripts/results.sh"], False
    for word in sys.argv[1:]:
        if skip:
            skip = False
        elif word in ("--dorsa", "--output", "--keep-sessions"):
            skip = True
        else:
            words.append(word)
    return " ".join(words)


def therapy_title(path):
    try:
        for line in (REPO / path).read_text().splitlines():
            m = re.match(r'\s*therapy\s+"(.*)"', line)
            if m:
                return m.group(1)
    except OSError:
        pass
    return Path(path).stem


def default_controller(dorsa):
    help_text = subprocess.run([dorsa, "run", "--help"], capture_output=True, text=True).stdout
    m = re.search(r"(\S+) \(default\)", help_text.split("--controller", 1)[-1])
    return m.group(1).rstrip(",") if m else "twisting"


# ------------------------------------------------------------------------- checking the keys

def report_reads():
    """Every key path this file reads from a report: report.get("k"), x.report.get("k"),
    report["k"], and reads chained on those (report.get("a", {}).get("b")), plus INDIRECT_READS."""
    def path(node):
        if isinstance(node, ast.Name) and node.id == "report":
            return ()
        if isinstance(node, ast.Attribute) and node.attr == "report":
            return ()
        if isinstance(node, ast.BoolOp) and isinstance(node.op, ast.Or):
            return path(node.values[0])
        key = None
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "get" and node.args):
            inner, key = path(node.func.value), node.args[0]
        elif isinstance(node, ast.Subscript):
            inner, key = path(node.value), node.slice
        else:
            return None
        if inner is None or not isinstance(key, ast.Constant) or not isinstance(key.value, str):
            return None
        return inner + (key.value,)

    reads = set(INDIRECT_READS)
    for node in ast.walk(ast.parse(Path(__file__).read_text())):
        found = path(node)
        if found:
            reads.add(found)
    return sorted(reads, key=str)


def check_report(report_path, outcomes, events):
    """Problems of a real report for this script: a key it reads that the report lacks, a schema
    version it does not know, an outcome or event kind it names that dorsa does not have."""
    report = json.loads(Path(report_path).read_text())
    problems = []
    if report.get("schema_version") != REPORT_SCHEMA_VERSION:
        problems.append(f"schema_version {report.get('schema_version')!r}, "
                        f"expected {REPORT_SCHEMA_VERSION}")
    for keys in report_reads():
        at, where = report, []
        for k in keys:
            where.append(str(k))
            if isinstance(k, int):
                ok = isinstance(at, list) and len(at) > k
            else:
                ok = isinstance(at, dict) and k in at
            if not ok:
                problems.append(f"reads {'.'.join(where)}, which the report does not have")
                break
            at = at[k]
    for name in OUTCOME_RANK:
        if name != "error" and name not in outcomes:
            problems.append(f"OUTCOME_RANK names outcome {name!r}, which dorsa does not have")
    for name in outcomes:
        if name not in OUTCOME_RANK and name != "running":
            problems.append(f"outcome {name!r} has no rank in OUTCOME_RANK")
    for keys in report_reads():
        if keys[0] == "event_counts" and len(keys) > 1 and keys[1] not in events:
            problems.append(f"reads event kind {keys[1]!r}, which dorsa does not have")
    return problems


def parse_list(text):
    return [x for x in re.split(r"[,\s]+", text) if x]


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--check-report":
        checker = argparse.ArgumentParser(description="check the keys this script reads")
        checker.add_argument("--check-report", required=True, metavar="REPORT_JSON")
        checker.add_argument("--outcomes", required=True, help="dorsa's outcomes, comma-separated")
        checker.add_argument("--events", required=True, help="dorsa's event kinds, comma-separated")
        a = checker.parse_args()
        problems = check_report(a.check_report, parse_list(a.outcomes), parse_list(a.events))
        for p in problems:
            print(f"results.py: {p}", file=sys.stderr)
        print(f"{len(report_reads())} key paths read, {len(problems)} problems")
        return 1 if problems else 0

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dorsa", required=True, help="the dorsa binary")
    parser.add_argument("--output", required=True, help="the markdown file to write")
    parser.add_argument("--quick", action="store_true",
                        help="one therapy (the first), one seed (the first): a smoke run")
    parser.add_argument("--therapy", action="append", help="therapy script (repeatable)")
    parser.add_argument("--controllers", help="comma-separated (default: all five)")
    parser.add_argument("--bodies", help="comma-separated (default: all six)")
    parser.add_argument("--seeds", help="comma-separated (default: 1,2,3)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--models", help="models folder (default: the one dorsa was built with)")
    parser.add_argument("--keep-sessions", help="keep the sessions in this folder")
    parser.add_argument("--faults", action="store_true",
                        help="add the fault-injection runs to a partial matrix")
    parser.add_argument("--no-faults", action="store_true",
                        help="leave out the fault-injection runs of the full matrix")
    parser.add_argument("--faults-only", action="store_true",
                        help="only the fault-injection runs (and the safety section)")
    args = parser.parse_args()

    therapies = args.therapy or list(THERAPIES)
    controllers = parse_list(args.controllers) if args.controllers else list(CONTROLLERS)
    bodies = parse_list(args.bodies) if args.bodies else list(BODIES)
    seeds = [int(s) for s in parse_list(args.seeds)] if args.seeds else list(SEEDS)
    if args.quick:
        therapies, seeds = therapies[:1], seeds[:1]
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    for therapy in therapies:
        if not (REPO / therapy).is_file() and not Path(therapy).is_file():
            parser.error(f"therapy script not found: {therapy}")

    jobs = [Job(t, c, b, s, False) for t in therapies for c in controllers for b in bodies
            for s in seeds]
    # The volunteers guarding: every controller, the first seed.
    jobs += [Job(t, c, b, seeds[0], True) for t in therapies for c in controllers for b in bodies
             if b in VOLUNTEERS]
    if args.faults_only:
        jobs = []
    # Every injectable fault once, in the first movement at speed (docs/safety.md).
    # (With the full matrix, or when asked: a partial matrix is about the rows it names.)
    if args.faults or args.faults_only or (
            not args.no_faults and not args.quick and not args.therapy and not args.bodies):
        jobs += [Job(FAULT_THERAPY, default_controller(args.dorsa), body, seeds[0], False, fault)
                 for fault, body in FAULTS]
    start = time.monotonic()
    runs = run_matrix(args, jobs)
    wall_s = time.monotonic() - start

    named = [(t, therapy_title(t)) for t in therapies]
    text = document(args, runs, wall_s, named, bodies, controllers, seeds,
                    default_controller(args.dorsa))
    output = Path(args.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(output.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(output)
    print(f"wrote {output}: {len(runs)} sessions in {wall_s:.0f} s", file=sys.stderr)
    failed = [r for r in runs if r.error]
    if failed:
        print(f"{len(failed)} runs failed (see the document)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
