#!/usr/bin/python3
"""`hilemu scenario --junit FILE` (and `hilemu run --junit`'s usage rule) as a CI server reads the report.

  junit_report_test.py HILEMU

Runs the whole FMVSS 126 series offline on b_segment (about a second each) with the example ESC stand-in
(`--esc 1`: PASS, exit 0) and without it (FAIL, exit 1: the car spins, docs/validation.md), and parses
each report with xml.etree the way Jenkins and GitLab read JUnit XML (testsuites / testsuite / testcase /
failure). A pipeline must see one test case per run of the series, the A determination included, with a
failure exactly for the runs the verdict failed and its reason, counts that agree with the test cases,
and an exit status that the report leaves as it was.
"""

import csv
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ElementTree

HILEMU = None


def scenario(directory, *options):
    """(exit status, parsed report, the sine_with_dwell table's rows) of hilemu scenario fmvss126."""
    out = os.path.join(directory, "out")
    report = os.path.join(directory, "report.xml")
    process = subprocess.run([HILEMU, "scenario", "fmvss126", "--vehicle", "b_segment", "--out", out, "--junit",
                              report, *options], capture_output=True, text=True, timeout=300)
    with open(os.path.join(out, "sine_with_dwell.csv"), encoding="utf-8") as file:
        rows = list(csv.DictReader(file))
    return process.returncode, ElementTree.parse(report).getroot(), rows


class FmvssSeriesReport(unittest.TestCase):
    def check_structure(self, root, rows):
        self.assertEqual(root.tag, "testsuites")
        suites = root.findall("testsuite")
        self.assertEqual(len(suites), 1)
        suite = suites[0]
        cases = suite.findall("testcase")
        failed = [case for case in cases if case.find("failure") is not None]
        for element in (root, suite):
            self.assertEqual(int(element.get("tests")), len(cases))
            self.assertEqual(int(element.get("failures")), len(failed))
            self.assertEqual(int(element.get("errors")), 0)
        # One test case per sine-with-dwell run (named as its CSV) after the A determination.
        self.assertEqual(cases[0].get("classname"), "fmvss126.slowly_increasing_steer")
        self.assertEqual(cases[0].get("name"), "a_determination")
        self.assertIsNone(cases[0].find("failure"), "b_segment's A is found with and without ESC")
        swd = cases[1:]
        self.assertEqual([case.get("name") for case in swd], [row["run"] for row in rows])
        for case, row in zip(swd, rows):
            self.assertEqual(case.get("classname"), "fmvss126.sine_with_dwell")
            output = case.find("system-out").text
            self.assertIn("yaw_ratio_1000ms = ", output)
            self.assertIn("yaw_ratio_1750ms = ", output)
            self.assertIn("lateral_displacement = ", output)
            failure = case.find("failure")
            self.assertEqual(failure is None, row["passed[-]"] == "1", case.get("name"))
            if failure is not None:
                self.assertEqual(failure.get("message"), row["remark"])
                self.assertTrue(failure.get("message").startswith("FAIL: "))
        properties = {p.get("name"): p.get("value") for p in suite.find("properties").findall("property")}
        self.assertEqual(properties["vehicle"], "b_segment")
        self.assertEqual(properties["a"], "34.5 deg")
        return properties, failed

    def test_a_passing_series_reports_every_run_as_passed_and_exits_0(self):
        with tempfile.TemporaryDirectory() as directory:
            status, root, rows = scenario(directory, "--esc", "1")
            self.assertEqual(status, 0)
            properties, failed = self.check_structure(root, rows)
            self.assertEqual(failed, [])
            self.assertEqual(len(rows), 28)
            self.assertTrue(properties["verdict"].startswith("PASS: 28 of 28"))

    def test_a_failing_series_reports_each_failed_run_with_its_reason_and_exits_1(self):
        with tempfile.TemporaryDirectory() as directory:
            status, root, rows = scenario(directory)
            self.assertEqual(status, 1, "the report leaves the exit status as it was")
            properties, failed = self.check_structure(root, rows)
            self.assertGreater(len(failed), 0)
            self.assertEqual(len(failed), sum(1 for row in rows if row["passed[-]"] == "0"))
            self.assertTrue(properties["verdict"].startswith("FAIL: "))
            # The reason carries '>' ("47.4 % of the peak > 35 %"): escaped, or the parse above had failed.
            self.assertTrue(any(">" in case.find("failure").get("message") for case in failed))


class RunUsage(unittest.TestCase):
    def test_run_refuses_junit_without_a_scenario_before_touching_a_bus(self):
        process = subprocess.run([HILEMU, "run", "--junit", "report.xml", "--iface", "nonexistent0"],
                                 capture_output=True, text=True, timeout=60)
        self.assertEqual(process.returncode, 2)
        self.assertIn("--junit needs --scenario NAME", process.stderr)


if __name__ == "__main__":
    HILEMU = sys.argv.pop(1)
    unittest.main(verbosity=1)
