#!/usr/bin/env python3
"""scripts/results.sh end to end: a tiny therapy on two bodies, every controller, one seed.

Checks the document's structure, that every number in its tables is what `dorsa report --json`
says of the kept session it came from, and that the verdicts follow from those numbers. Reads the
markdown as a reader would; shares no code with the generator.

Usage: results_generator_test.py --dorsa BIN --generator scripts/results.sh
"""

import argparse
import json
import math
import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

TINY = """therapy "Tiny rotation"
rotation left 6 deg in 4 s
hold 3 s
neutral in 4 s
"""
CONTROLLERS = ["twisting", "twisting-implicit", "twisting-kalman", "twisting-dob",
               "twisting-dob-implicit", "twisting-paper", "twisting-paper-implicit", "pd", "linear"]
BODIES = ["soft", "volunteer1"]
ARGS = None


def largest(values):
    present = [v for v in values if v is not None]
    return max(present) if present else None


def number(cell):
    """The leading number of a cell ("0.151 (theta22)", "3.5 / 3.7"), or None for n/a."""
    m = re.match(r"\s*(-?[0-9.]+(?:e[+-]?[0-9]+)?)", cell)
    return float(m.group(1)) if m else None


def decimals_of(cell):
    m = re.match(r"\s*-?[0-9]+(?:\.([0-9]+))?", cell)
    return len(m.group(1) or "") if m else 0


def assert_printed(test, cell, value, what, significant=False):
    """The cell shows `value` rounded as printed (decimals, or 4 significant digits)."""
    if value is None:
        test.assertIn(cell.strip(), ("n/a", "never"), f"{what}: expected n/a, table says {cell}")
        return
    shown = number(cell)
    test.assertIsNotNone(shown, f"{what}: expected {value}, table says {cell!r}")
    if significant:
        tolerance = 0.5 * 10 ** (math.floor(math.log10(abs(value))) - 3) if value else 1e-12
    else:
        tolerance = 0.5 * 10 ** -decimals_of(cell)
    test.assertLessEqual(abs(shown - value), tolerance * 1.0001 + 1e-12,
                         f"{what}: table {cell!r}, report {value}")


def tables(markdown):
    """Every table of the document: (heading above it, header cells, rows of cells)."""
    out, heading, lines = [], None, markdown.splitlines()
    k = 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("#"):
            heading = line.lstrip("#").strip()
        if line.startswith("| ") and k + 1 < len(lines) and lines[k + 1].startswith("| ---"):
            header = [c.strip() for c in line.strip().strip("|").split(" | ")]
            rows = []
            k += 2
            while k < len(lines) and lines[k].startswith("|"):
                rows.append([c.strip() for c in lines[k].strip().strip("|").split(" | ")])
                k += 1
            out.append((heading, header, rows))
            continue
        k += 1
    return out


class ResultsGenerator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="dorsa-results-test-")
        root = Path(cls.tmp.name)
        script = root / "tiny.dorsa"
        script.write_text(TINY)
        cls.output = root / "results.md"
        cls.sessions = root / "sessions"
        cls.done = subprocess.run(
            [ARGS.generator, "--quick", "--dorsa", ARGS.dorsa, "--therapy", str(script),
             "--bodies", ",".join(BODIES), "--jobs", "2", "--output", str(cls.output),
             "--keep-sessions", str(cls.sessions)], capture_output=True, text=True, timeout=300)
        cls.markdown = cls.output.read_text() if cls.output.exists() else ""
        cls.reports = {}
        for manifest in cls.sessions.glob("*/*/*/manifest.json"):
            job = manifest.parent.parent.parent.name  # tiny-CONTROLLER-BODY-sSEED[-guarding]
            report = subprocess.run([ARGS.dorsa, "report", str(manifest.parent), "--json"],
                                    capture_output=True, text=True, check=True)
            cls.reports[job] = json.loads(report.stdout)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def report(self, controller, body, guarding=False):
        key = f"tiny-{controller}-{body}-s1" + ("-guarding" if guarding else "")
        self.assertIn(key, self.reports, f"no kept session {key}: {sorted(self.reports)}")
        return self.reports[key]

    def test_runs_every_cell_and_exits_0(self):
        self.assertEqual(self.done.returncode, 0, self.done.stderr)
        # Every controller × 2 bodies, and the volunteer guarding under every controller.
        self.assertEqual(len(self.reports), 3 * len(CONTROLLERS), sorted(self.reports))
        self.assertIn("wrote", self.done.stderr)

    def test_document_has_its_parts(self):
        md = self.markdown
        self.assertTrue(md.startswith("# Results"), md[:200])
        for part in ("quick smoke run", "| software | dorsa ", "| machine | ", "| date | ",
                     "wall time", "| seeds | 1", "## Tiny rotation", "## Volunteers guarding",
                     "## The targets, checked", "adds deg² to (deg/s)²"):
            self.assertIn(part, md)
        for n in range(1, 5):
            self.assertRegex(md, rf"\*\*{n}\. ")
        for n in range(1, 4):
            self.assertRegex(md, rf"\*\*{n}\. [^\n]*\*\* — (met|\*\*MISSED\*\*)")

    def main_table(self):
        found = [t for t in tables(self.markdown) if t[0] == "Tiny rotation"]
        self.assertEqual(len(found), 1)
        return found[0]

    def test_tracking_table_numbers_are_the_reports(self):
        _, header, rows = self.main_table()
        self.assertEqual(len(rows), len(CONTROLLERS) * len(BODIES))
        col = {name: header.index(name) for name in header}
        for row in rows:
            self.assertEqual(len(row), len(header), row)
            controller, body = row[0].strip("`"), row[1]
            r = self.report(controller, body)
            what = f"{controller}/{body}"
            self.assertEqual(row[col["outcome"]].startswith("completed"),
                             r["outcome"] == "completed", what)
            assert_printed(self, row[col["max err (deg)"]], r["max_abs_error_deg"], what + " max")
            if r["max_abs_error_joint"]:
                self.assertIn(f"({r['max_abs_error_joint']})", row[col["max err (deg)"]])
            assert_printed(self, row[col["RMS err (deg)"]], r["rms_error_deg"], what + " rms")
            assert_printed(self, row[col["t to 0.25° (s)"]], r["convergence_time_s"],
                           what + " convergence")
            share = r["band_share_settled"]
            assert_printed(self, row[col["in band (%)"]], None if share is None else 100 * share,
                           what + " in band")
            assert_printed(self, row[col["vel-est RMS (deg/s)"]],
                           r["velocity_estimate_rms_deg_s"], what + " vel rms")
            assert_printed(self, row[col["vel-est max (deg/s)"]],
                           r["velocity_estimate_max_deg_s"], what + " vel max")
            for column, key in (("hold p-p meas (deg)", "hold_peak_to_peak_max_deg"),
                                ("hold norm amp meas (deg)", "hold_norm_amplitude_max_deg"),
                                ("hold p-p true (deg)", "hold_true_peak_to_peak_max_deg"),
                                ("hold norm amp true (deg)", "hold_true_norm_amplitude_max_deg"),
                                ("err norm max (deg)", "error_norm_max_settled_deg")):
                assert_printed(self, row[col[column]], r[key], f"{what} {column}")
            measured, true = row[col["pad max meas / true (N)"]].split(" / ")
            assert_printed(self, measured, largest(r["max_pad_force_N"]), what + " pad")
            assert_printed(self, true, largest(r["max_true_pad_force_N"]), what + " true pad")
            assert_printed(self, row[col["trunk vs plan max (deg)"]],
                           largest(a["max_abs_deg"] for a in r["trunk_vs_plan"]), what + " trunk")
            assert_printed(self, row[col["eq. 31 max (deg² + (deg/s)²)"]],
                           r["mse_eq31_max_settled"], what + " eq31", significant=True)

    def test_guarding_table_numbers_are_the_reports(self):
        found = [t for t in tables(self.markdown) if t[0] == "Volunteers guarding"]
        self.assertEqual(len(found), 1)
        _, header, rows = found[0]
        self.assertEqual(len(rows), len(CONTROLLERS))
        col = {name: header.index(name) for name in header}
        for row in rows:
            r = self.report(row[0].strip("`"), row[1], guarding=True)
            self.assertEqual(row[col["outcome"]], r["outcome"])
            self.assertEqual(int(row[col["force holds"]]), r["event_counts"].get("force_hold", 0))
            assert_printed(self, row[col["paused (s)"]], r["paused_s"], "paused")
            assert_printed(self, row[col["max err (deg)"]], r["max_abs_error_deg"], "max")
            measured, _ = row[col["pad max meas / true (N)"]].split(" / ")
            assert_printed(self, measured, largest(r["max_pad_force_N"]), "pad")
            if r["end_reason"]:
                self.assertIn(r["end_reason"]["kind"], row[col["why it ended"]])

    def test_verdicts_follow_from_the_reports(self):
        # 1: the default controller within 0.5° and 50 N, every body, completed.
        ok = all(self.report("twisting", b)["outcome"] == "completed"
                 and self.report("twisting", b)["max_abs_error_deg"] <= 0.5
                 and max(self.report("twisting", b)["max_pad_force_N"]) <= 50.0 for b in BODIES)
        self.assertRegex(self.markdown, r"\*\*1\. [^\n]*\*\* — " + ("met" if ok else "\\*\\*MISSED"))
        worst = max(self.report("twisting", b)["max_abs_error_deg"] for b in BODIES)
        self.assertIn(f"Worst max settled error {worst:.3f}°", self.markdown)
        # 2: implicit ≤ ½ explicit on the truth, both figures, every body where both runs have
        # them; for the default and for the published scheme, each its own verdict.
        for implicit, explicit, label in (
                ("twisting-implicit", "twisting", "the default"),
                ("twisting-paper-implicit", "twisting-paper", "the published scheme (eq. 30)")):
            pairs = [(self.report(implicit, b)[k], self.report(explicit, b)[k])
                     for b in BODIES for k in ("hold_true_peak_to_peak_max_deg",
                                               "hold_true_norm_amplitude_max_deg")]
            judged = [(a, e) for a, e in pairs if a is not None and e]
            ok = bool(judged) and all(a <= 0.5 * e for a, e in judged)
            self.assertRegex(self.markdown,
                             r"\*\*2(\. [^\n]*?|, continued): " + re.escape(label)
                             + r"\*\* — " + ("met" if ok else "\\*\\*MISSED"))
        # 3: twisting's max and RMS errors at most 80 % of PD's on every body.
        ok = all(self.report("twisting", b)[k] <= 0.8 * self.report("pd", b)[k]
                 for b in BODIES for k in ("max_abs_error_deg", "rms_error_deg"))
        self.assertRegex(self.markdown, r"\*\*3\. [^\n]*\*\* — " + ("met" if ok else "\\*\\*MISSED"))

    def test_each_figure_is_the_worst_over_the_seeds(self):
        root = Path(self.tmp.name) / "seeds"
        root.mkdir()
        output, sessions = root / "results.md", root / "sessions"
        done = subprocess.run(
            [ARGS.generator, "--dorsa", ARGS.dorsa, "--therapy", str(Path(self.tmp.name) /
                                                                    "tiny.dorsa"),
             "--controllers", "twisting", "--bodies", "soft", "--seeds", "1,2",
             "--output", str(output), "--keep-sessions", str(sessions)],
            capture_output=True, text=True, timeout=120)
        self.assertEqual(done.returncode, 0, done.stderr)
        reports = []
        for manifest in sorted(sessions.glob("*/*/*/manifest.json")):
            report = subprocess.run([ARGS.dorsa, "report", str(manifest.parent), "--json"],
                                    capture_output=True, text=True, check=True)
            reports.append(json.loads(report.stdout))
        self.assertEqual(sorted(r["seed"] for r in reports), [1, 2])
        self.assertIn("| seeds | 1, 2", output.read_text())
        _, header, rows = [t for t in tables(output.read_text()) if t[0] == "Tiny rotation"][0]
        self.assertEqual(len(rows), 1)
        row = dict(zip(header, rows[0]))
        for column, key in (("max err (deg)", "max_abs_error_deg"),
                            ("RMS err (deg)", "rms_error_deg"),
                            ("vel-est max (deg/s)", "velocity_estimate_max_deg_s"),
                            ("hold p-p true (deg)", "hold_true_peak_to_peak_max_deg"),
                            ("eq. 31 max (deg² + (deg/s)²)", "mse_eq31_max_settled")):
            assert_printed(self, row[column], max(r[key] for r in reports), column,
                           significant=key.startswith("mse"))
        assert_printed(self, row["in band (%)"],
                       100 * min(r["band_share_settled"] for r in reports), "in band")
        worst = max(reports, key=lambda r: r["max_abs_error_deg"])
        self.assertIn(f"({worst['max_abs_error_joint']})", row["max err (deg)"])

    def test_bad_arguments_give_a_clear_error(self):
        done = subprocess.run([ARGS.generator, "--dorsa", ARGS.dorsa, "--therapy",
                               "no-such-script.dorsa", "--output", "/dev/null"],
                              capture_output=True, text=True, timeout=60)
        self.assertEqual(done.returncode, 2)
        self.assertIn("therapy script not found", done.stderr)
        done = subprocess.run([ARGS.generator, "--dorsa", "/no/such/dorsa"], capture_output=True,
                              text=True, timeout=60)
        self.assertEqual(done.returncode, 2)
        self.assertIn("not an executable", done.stderr)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--dorsa", required=True)
    parser.add_argument("--generator", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
