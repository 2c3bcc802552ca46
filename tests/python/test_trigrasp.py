"""The trigrasp Python module against the command-line planner: the same cloud and seed give the
same JSON; arrays are read in place whatever their layout; bad arrays and options are ValueErrors.
Run by ctest (python.module) with PYTHONPATH at the module, TRIGRASP_PLAN the CLI and
TRIGRASP_DATA_DIR the shared data."""
import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import trigrasp

DATA = os.environ.get("TRIGRASP_DATA_DIR", "")
PLANNER = os.environ.get("TRIGRASP_PLAN", "")
VIEW = os.path.join(DATA, "views", "mug_v0.pcd")
# Seconds: a budget no plan here reaches, so that the grasps depend on the seed alone, never on
# how fast each run went (the CLI and the module are compared on it).
UNTIMED = 120.0


def cli_json(path, *flags):
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "plan.json")
        run = subprocess.run([PLANNER, path, "--json", out, "--budget", str(UNTIMED), *flags], capture_output=True, text=True)
        if run.returncode not in (0, 3):  # 0 a grasp, 3 none; anything else is a failure
            raise AssertionError(f"trigrasp-plan exited {run.returncode}: {run.stderr}")
        with open(out, encoding="utf-8") as f:
            report = json.load(f)
    if report["deadline_hit"]:
        raise AssertionError("the CLI's plan hit its deadline: the comparison would depend on timing")
    return report


def plan(points, **options):
    """trigrasp.plan with the untimed budget, checked not to have hit its deadline."""
    report = trigrasp.plan(points, time_budget=UNTIMED, **options)
    if report["deadline_hit"]:
        raise AssertionError("the module's plan hit its deadline: the comparison would depend on timing")
    return report


def without_times(report):
    """The report without what differs between two runs of one plan: times and the CLI's epsilon."""
    report = json.loads(json.dumps(report))
    report.pop("seconds", None)
    for g in report["grasps"]:
        g.pop("quality", None)
    return report


@unittest.skipUnless(os.path.exists(VIEW), f"the shared data is missing ({VIEW}): pass TRIGRASP_DATA_DIR")
class PlanLikeTheCommandLine(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.points, cls.viewpoint = trigrasp.read_cloud(VIEW)

    def test_the_same_report_as_the_command_line(self):
        result = plan(self.points, viewpoint=self.viewpoint, seed=3)
        cli = cli_json(VIEW, "--seed", "3")
        self.assertEqual(result["schema"], "trigrasp-plan/4")
        self.assertEqual(set(result.keys()), set(cli.keys()))
        self.assertGreater(len(result["grasps"]), 0)
        self.assertEqual(set(result["grasps"][0].keys()), set(cli["grasps"][0].keys()))
        self.assertEqual(without_times(result), without_times(cli))

    def test_read_cloud_gives_float32_points_and_the_viewpoint(self):
        self.assertEqual(self.points.dtype, np.float32)
        self.assertEqual(self.points.shape[1], 3)
        self.assertEqual(len(self.viewpoint), 3)
        self.assertTrue(np.isfinite(self.points).all())

    def test_any_layout_in_place_the_same_grasps(self):
        reference = without_times(plan(self.points, viewpoint=self.viewpoint))
        as_double = self.points.astype(np.float64)  # float32 values are exact in float64
        self.assertEqual(without_times(plan(as_double, viewpoint=self.viewpoint)), reference)
        padded = np.zeros((len(self.points), 5), dtype=np.float32)
        padded[:, 1:4] = self.points
        strided = padded[:, 1:4]  # not contiguous: read through its strides, not copied
        self.assertFalse(strided.flags["C_CONTIGUOUS"])
        self.assertEqual(without_times(plan(strided, viewpoint=self.viewpoint)), reference)
        fortran = np.asfortranarray(self.points)
        self.assertEqual(without_times(plan(fortran, viewpoint=self.viewpoint)), reference)

    def test_options_by_their_names(self):
        result = plan(self.points, viewpoint=self.viewpoint, root_frame="base", approach={"enabled": False},
                               front_end={"voxel_leaf": 0.012}, search={"triplets_per_shape": 2})
        self.assertEqual(result["frame"], "base")
        self.assertTrue(all(not g["pre_grasp"]["planned"] for g in result["grasps"]))
        cli = cli_json(VIEW, "--frame", "base", "--no-approach", "--leaf", "0.012", "--triplets", "2")
        self.assertEqual(without_times(result), without_times(cli))


    def test_the_table_like_the_command_line(self):
        # The views' table, z = -0.10 m, given with an unnormalised normal: the same plane.
        result = plan(self.points, viewpoint=self.viewpoint, support_plane=(0, 0, 2, 0.2))
        self.assertEqual(result["support_plane"], [0, 0, 1, 0.1])
        for g in result["grasps"]:
            if g["usable"]:
                self.assertTrue(g["above_table"])
                self.assertLessEqual(g["table_depth"], 0.002)  # RankingOptions::max_below_table
        cli = cli_json(VIEW, "--table", "0", "0", "1", "0.1")
        self.assertEqual(without_times(result), without_times(cli))


class BadInput(unittest.TestCase):
    def test_wrong_shape_or_type_is_a_value_error(self):
        for bad in (np.zeros((10, 2), np.float32), np.zeros((10, 3), np.int32), np.zeros((10, 3, 1), np.float64),
                    np.zeros(30, np.float64)):
            with self.assertRaisesRegex(ValueError, r"\(N, 3\) float32 or float64"):
                trigrasp.plan(bad)

    def test_bad_options_are_value_errors_with_the_librarys_message(self):
        points = np.random.default_rng(1).uniform(-0.05, 0.05, (500, 3)).astype(np.float32)
        with self.assertRaisesRegex(ValueError, "mu"):
            trigrasp.plan(points, mu=-1.0)
        with self.assertRaisesRegex(ValueError, "unknown option"):
            trigrasp.plan(points, no_such_option=1)
        with self.assertRaisesRegex(ValueError, "front_end.no_such"):
            trigrasp.plan(points, front_end={"no_such": 1})
        with self.assertRaisesRegex(ValueError, "support_plane"):
            trigrasp.plan(points, support_plane=(0, 0, 0, 1))

    def test_an_unreadable_file_is_an_error(self):
        with self.assertRaises(RuntimeError):
            trigrasp.read_cloud("/nonexistent/cloud.pcd")


if __name__ == "__main__":
    unittest.main()
