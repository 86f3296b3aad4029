#!/usr/bin/python3
"""tools/plot on the directory `hilemu scenario fmvss126` writes: the figures exist, and every criterion
is marked where hilemu's own analysis put it.

  /usr/bin/python3 tests/tools/fmvss126_plot_test.py HILEMU     (ctest passes the built hilemu)

A plot that marks COS + 1.000 s a few tens of milliseconds off, or draws the 35 % limit of the wrong
peak, shows a pass where the regulation fails the car (and the reverse): the yaw rate of a spinning car
changes by several deg/s in 50 ms. So the marks are compared, artist by artist, with the rows of
sine_with_dwell.csv, and the drawn (filtered, zeroed) curves with the values hilemu read off its own
filtered channels: the curve must pass through the yaw-rate peak and the measured ratios hilemu reports,
and the steering through 5 deg at BOS and 0 at COS.
"""

import csv
import math
import os
import subprocess
import sys
import tempfile
import unittest
import importlib.machinery
import importlib.util

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
PLOT = os.path.join(SOURCE, "tools", "plot")
HILEMU = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(SOURCE, "build", "release", "tools", "hilemu",
                                                                 "hilemu")
# One run of each series: counter-clockwise at 5 A (the first with the displacement checked) and
# clockwise at 2.5 A (not checked, below 5 A).
RUNS = ("swd_ccw_08", "swd_cw_03")


def load_plot():
    loader = importlib.machinery.SourceFileLoader("hilemu_plot", PLOT)
    spec = importlib.util.spec_from_loader("hilemu_plot", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


plot = load_plot()
np = plot.np


def table_rows(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {row["run"]: {key: (value if key in ("run", "remark") else float(value)) for key, value in row.items()}
            for row in rows}


def artists(figure, gid):
    """Every line of the figure with this gid."""
    return [line for axes in figure.axes for line in axes.get_lines() if line.get_gid() == gid]


def curve(axes, label):
    (line,) = [line for line in axes.get_lines() if line.get_label() == label]
    return np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float)


class Fmvss126Plots(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.temporary = tempfile.TemporaryDirectory(prefix="fmvss126_plot_")
        cls.directory = os.path.join(cls.temporary.name, "semar_t")
        run = subprocess.run([HILEMU, "scenario", "fmvss126", "--vehicle", "semar_t", "--out", cls.directory],
                             capture_output=True, text=True)
        # semar_t without ESC fails the test (docs/validation.md): exit 1 = done, verdict negative.
        assert run.returncode == 1, run.stdout + run.stderr
        cls.out = os.path.join(cls.temporary.name, "plots")
        cls.plotted = subprocess.run([sys.executable, PLOT, cls.directory, "--runs", *RUNS, "--out", cls.out],
                                     capture_output=True, text=True)
        cls.table = table_rows(os.path.join(cls.directory, "sine_with_dwell.csv"))
        cls.summary, _, _ = plot.read_fmvss126(cls.directory)
        cls.required = plot.metric(cls.summary, "lateral_displacement_required")

    @classmethod
    def tearDownClass(cls):
        cls.temporary.cleanup()

    def figure(self, name):
        figure = plot.sine_with_dwell_figure(self.directory, self.table[name], self.summary, (6.4, 4.0))
        self.addCleanup(plot.plt.close, figure)
        return figure

    def test_writes_one_png_per_requested_run_and_the_two_overviews(self):
        self.assertEqual(self.plotted.returncode, 0, self.plotted.stderr)
        expected = [f"{name}.png" for name in RUNS] + ["fmvss126_overview.png", "fmvss126_sis.png"]
        self.assertEqual(self.plotted.stdout.split(), [os.path.join(self.out, name) for name in expected])
        for name in expected:
            path = os.path.join(self.out, name)
            with self.subTest(png=name):
                self.assertGreater(os.path.getsize(path), 20000, "a plot with curves, marks and text")
                image = plot.plt.imread(path)
                self.assertGreaterEqual(min(image.shape[:2]), 400)
                colours = np.unique(image[..., :3].reshape(-1, 3).round(2), axis=0)
                self.assertGreater(len(colours), 50, "not a blank or single-colour image")

    def test_time_marks_sit_at_the_tables_bos_cos_and_criteria_instants(self):
        for name in RUNS:
            row, figure = self.table[name], self.figure(name)
            bos, cos = row["beginning_of_steer[s]"], row["completion_of_steer[s]"]
            self.assertTrue(math.isfinite(bos) and math.isfinite(cos) and cos > bos + 1.5, row)
            expected = {"bos": bos, "cos": cos, "cos_1000": cos + 1.000, "cos_1750": cos + 1.750,
                        "bos_1070": bos + 1.07}
            for gid, instant in expected.items():
                with self.subTest(run=name, mark=gid):
                    lines = artists(figure, gid)
                    self.assertEqual(len(lines), 4, "on each of the four panels")
                    for line in lines:
                        self.assertEqual(list(line.get_xdata()), [instant, instant])

    def test_yaw_peak_limits_and_ratios_are_the_tables(self):
        for name in RUNS:
            row, figure = self.table[name], self.figure(name)
            peak, cos = row["yaw_rate_peak[deg/s]"], row["completion_of_steer[s]"]
            with self.subTest(run=name):
                (marker,) = artists(figure, "yaw_peak")
                self.assertEqual(list(marker.get_xdata()), [row["yaw_rate_peak_time[s]"]])
                self.assertEqual(list(marker.get_ydata()), [peak])
                for key, limit, offset in (("1000", 0.35, 1.000), ("1750", 0.20, 1.750)):
                    (bar,) = artists(figure, f"yaw_limit_{key}")
                    self.assertAlmostEqual(float(np.mean(bar.get_xdata())), cos + offset, places=12)
                    self.assertEqual(list(bar.get_ydata()), [limit * peak] * 2)
                    (measured,) = artists(figure, f"yaw_at_{key}")
                    self.assertEqual(list(measured.get_xdata()), [cos + offset])
                    self.assertAlmostEqual(measured.get_ydata()[0], row[f"yaw_ratio_{key}ms[%]"] / 100.0 * peak,
                                           places=12)
                # The peak lies after the reversal, towards the second half-wave (against the first steer).
                self.assertGreater(row["yaw_rate_peak_time[s]"], row["beginning_of_steer[s]"])
                self.assertLess(peak * row["direction[-]"], 0.0)

    def test_drawn_curves_pass_through_what_hilemu_measured_on_its_filtered_channels(self):
        # The curves are filtered here (the C++ filter, ported) from the CSV's 10 ms samples; hilemu filters
        # its 1 ms steps. Measured on semar_t's 52 runs: within 0.025 % of the peak on yaw rate (1e-9 with
        # --every 1), within 0.35 deg on the steering at BOS, where a 270 deg pattern moves ~1000 deg/s.
        # The yaw rate filtered at 10 Hz instead of 6 Hz is 0.07 % off at swd_ccw_08's peak: caught.
        for name in RUNS:
            row, figure = self.table[name], self.figure(name)
            steering_axes, yaw_axes = figure.axes[0], figure.axes[1]
            time, yaw = curve(yaw_axes, "filtered 6 Hz, zeroed")
            peak = row["yaw_rate_peak[deg/s]"]
            cos = row["completion_of_steer[s]"]
            with self.subTest(run=name):
                self.assertAlmostEqual(np.interp(row["yaw_rate_peak_time[s]"], time, yaw), peak,
                                       delta=4e-4 * abs(peak))
                for key, offset in (("1000", 1.000), ("1750", 1.750)):
                    self.assertAlmostEqual(np.interp(cos + offset, time, yaw) / peak,
                                           row[f"yaw_ratio_{key}ms[%]"] / 100.0, delta=1e-3)
                time, steering = curve(steering_axes, "filtered 10 Hz, zeroed")
                self.assertAlmostEqual(np.interp(row["beginning_of_steer[s]"], time, steering),
                                       5.0 * row["direction[-]"], delta=0.35)
                self.assertAlmostEqual(np.interp(cos, time, steering), 0.0, delta=0.35)

    def test_the_ported_filter_is_the_regulations_and_zeroes_on_the_zeroing_range(self):
        # One pass -3 dB at the cutoff (butterworth_filter.hpp), so forward-backward halves a sine there
        # with no delay; the channels are zeroed on the mean over the zeroing range (S7.11.5).
        sample_rate = 100.0
        sections = plot.butterworth_sections(6, 6.0, sample_rate)
        z = np.exp(-2j * math.pi * 6.0 / sample_rate)
        response = np.prod([(b0 + z * (b1 + z * b2)) / (1 + z * (a1 + z * a2)) for b0, b1, b2, a1, a2 in sections])
        self.assertAlmostEqual(abs(response), 1 / math.sqrt(2), places=12)
        time = np.arange(0.0, 20.0, 1 / sample_rate)
        sine = np.sin(2 * math.pi * 6.0 * time)
        filtered = plot.filter_zero_phase(sine, 6.0, sample_rate)
        middle = (time > 5) & (time < 15)
        self.assertLess(float(np.max(np.abs(filtered[middle] - 0.5 * sine[middle]))), 0.01, "half, in phase")
        offset = math.radians(2.0)
        run = {"time": time, "steering_wheel_angle": np.full_like(time, offset),
               "yaw_rate": np.where(time < 10, offset, 3 * offset), "lateral_acceleration": np.full_like(time, 0.5)}
        channels = plot.filtered_channels(run, 8.0, 9.0)
        self.assertAlmostEqual(float(np.max(np.abs(channels["steering_wheel_angle"]))), 0.0, places=9)
        self.assertAlmostEqual(float(np.max(np.abs(channels["lateral_acceleration"]))), 0.0, places=9)
        self.assertAlmostEqual(float(channels["yaw_rate"][-1]), 4.0, places=4)  # 3 x 2 deg/s - the 2 deg/s offset

    def test_displacement_is_held_against_its_requirement_only_from_5_a(self):
        self.assertEqual(self.required, 1.83, "semar_t is below 3500 kg GVWR: S5.2.3's 1.83 m")
        for name in RUNS:
            row, figure = self.table[name], self.figure(name)
            with self.subTest(run=name):
                (point,) = artists(figure, "displacement")
                self.assertEqual(list(point.get_xdata()), [row["beginning_of_steer[s]"] + 1.07])
                self.assertEqual(list(point.get_ydata()), [row["lateral_displacement[m]"]])
                requirement = artists(figure, "displacement_required")
                if row["displacement_checked[-]"] == 1.0:
                    self.assertEqual(len(requirement), 1)
                    self.assertEqual(list(requirement[0].get_ydata()), [1.83, 1.83])
                else:
                    self.assertEqual(requirement, [], "S5.2: no displacement requirement below 5 A")
        self.assertEqual(self.table["swd_ccw_08"]["displacement_checked[-]"], 1.0)
        self.assertEqual(self.table["swd_cw_03"]["displacement_checked[-]"], 0.0)

    def test_overview_and_sis_figures_carry_the_tables_and_the_limits(self):
        _, swd, sis = plot.read_fmvss126(self.directory)
        figure = plot.fmvss126_overview_figure(swd, self.summary, (6.4, 4.0))
        self.addCleanup(plot.plt.close, figure)
        for series in (1, 2):
            rows = [row for row in swd if row["series[-]"] == series]
            (line,) = artists(figure, f"ratio_1000_series_{series}")
            self.assertEqual(list(line.get_xdata()), [row["amplitude[deg]"] for row in rows])
            self.assertEqual(list(line.get_ydata()), [row["yaw_ratio_1000ms[%]"] for row in rows])
            (line,) = artists(figure, f"displacement_series_{series}")
            self.assertEqual(list(line.get_ydata()), [row["lateral_displacement[m]"] for row in rows])
        self.assertEqual(list(artists(figure, "limit_1000")[0].get_ydata()), [35.0, 35.0])
        self.assertEqual(list(artists(figure, "limit_1750")[0].get_ydata()), [20.0, 20.0])
        self.assertEqual(list(artists(figure, "displacement_required")[0].get_ydata()), [1.83, 1.83])
        a = plot.metric(self.summary, "a")
        self.assertEqual(artists(figure, "displacement_from")[0].get_xdata()[0], 5.0 * a)

        figure = plot.fmvss126_sis_figure(self.directory, sis, self.summary, (6.4, 4.0))
        self.addCleanup(plot.plt.close, figure)
        self.assertEqual(list(artists(figure, "a")[0].get_xdata()), [a, a])
        self.assertEqual(list(artists(figure, "line_0_3_g")[0].get_ydata()), [0.3, 0.3])
        for row in sis:
            (line,) = artists(figure, f"regression_{row['run']}")
            # hilemu's regression line crosses 0.3 g at the run's own A.
            x, y = (np.asarray(values, dtype=float) for values in (line.get_xdata(), line.get_ydata()))
            self.assertAlmostEqual(float(np.interp(0.3, y, x)), row["a[deg]"], places=6)

    def test_bad_input_is_refused_with_its_place_and_exit_status_2(self):
        old = os.path.join(self.temporary.name, "old")
        os.makedirs(old)
        for name in ("summary.json", "slowly_increasing_steer.csv"):
            with open(os.path.join(self.directory, name)) as source, open(os.path.join(old, name), "w") as target:
                target.write(source.read())
        with open(os.path.join(self.directory, "sine_with_dwell.csv")) as source:
            lines = source.read().splitlines()
        with open(os.path.join(old, "sine_with_dwell.csv"), "w") as target:
            target.write(lines[0].replace(",zeroing_end[s],beginning_of_steer[s],completion_of_steer[s],"
                                          "yaw_rate_peak_time[s]", "") + "\n")
        # Exit status 2, "could not do what was asked" (README "Exit status"), as for every bad input.
        result = subprocess.run([sys.executable, PLOT, old], capture_output=True, text=True)
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("sine_with_dwell.csv:1: error: no column zeroing_end[s], beginning_of_steer[s]", result.stderr)
        unknown = subprocess.run([sys.executable, PLOT, self.directory, "--runs", "swd_ccw_99", "--out", old],
                                 capture_output=True, text=True)
        self.assertEqual(unknown.returncode, 2, unknown.stderr)
        self.assertIn("no sine-with-dwell run swd_ccw_99", unknown.stderr)
        table = os.path.join(self.directory, "sine_with_dwell.csv")
        not_a_run = subprocess.run([sys.executable, PLOT, table, "--out", old], capture_output=True, text=True)
        self.assertEqual(not_a_run.returncode, 2, not_a_run.stderr)
        self.assertIn(f"{table}:1: error: not a hilemu scenario CSV", not_a_run.stderr)


if __name__ == "__main__":
    unittest.main()
