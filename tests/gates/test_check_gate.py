"""The gate itself fails on each hole: a missing figure, a worse one, a non-number."""
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import check_gate  # noqa: E402


class GateTest(unittest.TestCase):
    def setUp(self):
        self.base = {"slack": 0.05, "figures": {"a": {"value": 1.0, "better": "lower"},
                                                 "b": {"value": 90.0, "better": "higher"}}}

    def test_equal_and_better_pass(self):
        self.assertEqual(check_gate.check(self.base, {"a": 1.0, "b": 90.0})[0], [])
        failures, better = check_gate.check(self.base, {"a": 0.5, "b": 95.0})
        self.assertEqual(failures, [])
        self.assertEqual(len(better), 2)

    def test_within_slack_passes_beyond_fails(self):
        self.assertEqual(check_gate.check(self.base, {"a": 1.049, "b": 85.6})[0], [])
        self.assertEqual(len(check_gate.check(self.base, {"a": 1.051, "b": 90.0})[0]), 1)
        self.assertEqual(len(check_gate.check(self.base, {"a": 1.0, "b": 85.4})[0]), 1)

    def test_a_missing_figure_fails(self):
        failures, _ = check_gate.check(self.base, {"a": 1.0})
        self.assertEqual(len(failures), 1)
        self.assertIn("missing", failures[0])

    def test_a_non_number_fails(self):
        self.assertEqual(len(check_gate.check(self.base, {"a": float("nan"), "b": 90.0})[0]), 1)
        self.assertEqual(len(check_gate.check(self.base, {"a": None, "b": 90.0})[0]), 1)

    def test_demo_and_device_figures_are_picked(self):
        run = {"fc132": {"best": {"mean_m": 0.7, "p75_m": 0.9}, "seed-pf": {"mean_m": 2.4, "p75_m": 3.4},
                         "lsq": {"mean_m": 5.0}}}
        self.assertEqual(sorted(check_gate.demo_figures(run)),
                         ["fc132/best/mean_m", "fc132/best/p75_m", "fc132/seed-pf/mean_m", "fc132/seed-pf/p75_m"])
        self.assertEqual(check_gate.device_figures({"stack_bytes": 8000, "other": 1}), {"stack_bytes": 8000})
        # A scenario that vanished from the demo is a missing figure, not a pass.
        base = check_gate.baseline_of(check_gate.demo_figures(run))
        self.assertEqual(len(check_gate.check(base, {})[0]), 4)


if __name__ == "__main__":
    unittest.main()
