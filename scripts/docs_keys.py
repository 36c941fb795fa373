#!/usr/bin/env python3
"""Keeps the key tables of docs/config.md equal to `screwprop keys --markdown`.

usage: /usr/bin/python3 scripts/docs_keys.py --write [--bin PATH]   # rewrite the block
       /usr/bin/python3 scripts/docs_keys.py --check [--bin PATH]   # exit 1 when the block differs (a test)
The block lies between the two `<!-- screwprop keys --markdown: ... -->` lines of docs/config.md.
"""
import argparse
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN, END = "<!-- screwprop keys --markdown: begin -->", "<!-- screwprop keys --markdown: end -->"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true")
    mode.add_argument("--check", action="store_true")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "bin", "screwprop"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "config.md"))
    args = ap.parse_args()
    tables = subprocess.run([args.bin, "keys", "--markdown"], check=True, capture_output=True, text=True).stdout
    with open(args.doc) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        sys.exit(f"docs_keys: {args.doc} has no `{BEGIN}` ... `{END}` block")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    wanted = head + BEGIN + "\n\n" + tables + "\n" + END + tail
    if args.write:
        with open(args.doc, "w") as f:
            f.write(wanted)
        print(f"docs_keys: wrote the key tables of {os.path.relpath(args.doc, ROOT)}")
    elif wanted != text:
        sys.exit(f"docs_keys: the key tables of {os.path.relpath(args.doc, ROOT)} differ from `screwprop keys "
                 "--markdown`; run /usr/bin/python3 scripts/docs_keys.py --write")


if __name__ == "__main__":
    main()
