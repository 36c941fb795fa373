#!/usr/bin/python3
"""The docs runner (tests/docs/run_doc_blocks.py) catches drift: fixture docs with a wrong output, a wrong exit
code, a skip without reason, an unmarked or unfenced command, a bare `screwprop`, each fail it; a fixture that
follows the conventions passes. Also the output matcher alone (wildcards, order, blank runs).

usage: /usr/bin/python3 tests/docs/test_run_doc_blocks.py BUILD_DIR
"""
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import run_doc_blocks as runner  # noqa: E402

BUILD = None


def run_fixture(name):
    p = subprocess.run([sys.executable, os.path.join(HERE, "run_doc_blocks.py"), "--build", BUILD,
                        os.path.join(HERE, "fixtures", name)], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


class Matcher(unittest.TestCase):
    OUTPUT = "head\nsnow        ok       8.7052 kg   U 0.99\nclayey_soil  infeasible\ntail"

    def test_lines_in_order_with_others_between(self):
        self.assertIsNone(runner.missing_lines(["head", "snow ok 8.7052 kg ...", "", "tail"], self.OUTPUT))

    def test_wildcard_stands_for_any_text(self):
        self.assertIsNone(runner.missing_lines(["snow ... 8.70... kg ..."], self.OUTPUT))

    def test_a_changed_number_is_missing(self):
        self.assertEqual(runner.missing_lines(["snow ok 8.7053 kg ..."], self.OUTPUT), "snow ok 8.7053 kg ...")

    def test_order_counts(self):
        self.assertEqual(runner.missing_lines(["tail", "head"], self.OUTPUT), "head")

    def test_a_line_matches_whole_not_a_part(self):
        self.assertEqual(runner.missing_lines(["snow ok"], self.OUTPUT), "snow ok")

    def test_regex_characters_are_literal(self):
        self.assertEqual(runner.missing_lines(["U 0.9."], "U 0.99"), "U 0.9.")
        self.assertIsNone(runner.missing_lines(["a (b) [c] *d*"], "a (b) [c] *d*"))

    def test_directives(self):
        self.assertEqual(runner.parse_directives("skip (needs a cluster, and time)")[0]["skip"],
                         "needs a cluster, and time")
        self.assertEqual(runner.parse_directives("exit 2, timeout 30")[0], {"exit": 2, "timeout": 30})
        self.assertTrue(runner.parse_directives("skip")[1])
        self.assertTrue(runner.parse_directives("run faster")[1])


class Fixtures(unittest.TestCase):
    def test_a_doc_that_follows_the_conventions_passes(self):
        code, out = run_fixture("passes.md")
        self.assertEqual(code, 0, out)
        self.assertIn("skip", out)

    def test_a_wrong_output_fails(self):
        code, out = run_fixture("wrong_output.md")
        self.assertEqual(code, 1, out)
        self.assertIn("wrong_output.md:", out)
        self.assertIn("the output has no line", out)

    def test_a_wrong_exit_code_fails(self):
        code, out = run_fixture("wrong_exit.md")
        self.assertEqual(code, 1, out)
        self.assertIn("exit code 2, the doc expects 0", out)

    def test_a_failing_python_block_is_named(self):
        code, out = run_fixture("python_error.md")
        self.assertEqual(code, 1, out)
        self.assertIn("python_error.md:8: exit code 1", out)

    def test_markup_errors_fail(self):
        for name, message in [("skip_without_reason.md", "needs a reason"),
                              ("unmarked_text_command.md", "holds a command line"),
                              ("bare_program.md", "not a bare `screwprop`"),
                              ("indented_command.md", "an indented command line")]:
            with self.subTest(name):
                code, out = run_fixture(name)
                self.assertEqual(code, 1, out)
                self.assertIn(message, out)


if __name__ == "__main__":
    BUILD = os.path.abspath(sys.argv.pop(1))
    unittest.main()
