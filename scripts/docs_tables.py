#!/usr/bin/env python3
"""Keeps the tables the docs copy from the program equal to the program's own output.

usage: /usr/bin/python3 scripts/docs_tables.py --write [--bin PATH]   # rewrite the blocks
       /usr/bin/python3 scripts/docs_tables.py --check [--bin PATH]   # exit 1 when a block differs (a test)

Blocks (each between `<!-- NAME: begin -->` and `<!-- NAME: end -->`):
  docs/config.md  `screwprop keys --markdown`   every key of every section
  README.md       `screwprop exit codes`        the exit-code table of `screwprop --help`, as Markdown
"""
import argparse
import os
import re
import subprocess
import sys

from generated_blocks import update

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def keys_tables(binary):
    return subprocess.run([binary, "keys", "--markdown"], check=True, capture_output=True, text=True).stdout


def exit_code_table(binary):
    """The `Exit codes:` footer of `screwprop --help` ("  CODE  meaning" lines) as a Markdown table."""
    text = subprocess.run([binary, "--help"], check=True, capture_output=True, text=True).stdout
    if "Exit codes:" not in text:
        sys.exit("docs_tables: `screwprop --help` has no `Exit codes:` footer")
    rows = []
    for line in text.split("Exit codes:", 1)[1].splitlines():
        m = re.match(r"^\s+(\d+)\s{2}(.+)$", line)
        if m:
            rows.append(f"| {m.group(1)} | {m.group(2).replace('|', chr(92) + '|')} |")
    return "| exit code | meaning |\n|---|---|\n" + "\n".join(rows) + "\n"


BLOCKS = [
    ("docs/config.md", "screwprop keys --markdown", keys_tables),
    ("README.md", "screwprop exit codes", exit_code_table),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true")
    mode.add_argument("--check", action="store_true")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "bin", "screwprop"))
    args = ap.parse_args()
    update([(doc, name, make(args.bin)) for doc, name, make in BLOCKS], args.write, "docs_tables")


if __name__ == "__main__":
    main()
