"""Blocks of Markdown that a script writes: the text between `<!-- NAME: begin -->` and `<!-- NAME: end -->`.

Used by scripts/docs_tables.py (tables from the program), scripts/benchmark_report.py (benchmark tables from
results/benchmarks/) and scripts/docs_numbers.py (figures read from results/): each renders its blocks and
either writes them or, as a test, fails when a doc's block differs from what it renders.
"""
import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def replaced(text, name, content, doc):
    begin, end = f"<!-- {name}: begin -->", f"<!-- {name}: end -->"
    if begin not in text or end not in text:
        sys.exit(f"{doc} has no `{begin}` ... `{end}` block")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n\n" + content.rstrip("\n") + "\n\n" + end + tail


def update(blocks, write, script):
    """blocks: [(doc relative to the repository, block name, content)]. Writes them (write) or returns the
    list of stale `doc (name)` strings; exits 1 with a message naming them and the command when any is stale."""
    texts, stale = {}, []
    for doc, name, content in blocks:
        path = os.path.join(ROOT, doc)
        if doc not in texts:
            with open(path, encoding="utf-8") as f:
                texts[doc] = f.read()
        new = replaced(texts[doc], name, content, doc)
        if new != texts[doc]:
            stale.append(f"{doc} (`{name}`)")
        texts[doc] = new
    if write:
        for doc, text in texts.items():
            with open(os.path.join(ROOT, doc), "w", encoding="utf-8") as f:
                f.write(text)
        for s in stale:
            print(f"{script}: wrote {s}")
    elif stale:
        sys.exit(f"{script}: differs from what it renders: " + ", ".join(stale) +
                 f"; run /usr/bin/python3 scripts/{script}.py --write")


def arguments(doc, modes=("write", "check")):
    """The parser of a generating script: one of --write / --check (and any further modes) is required."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    group = ap.add_mutually_exclusive_group(required=True)
    for m in modes:
        group.add_argument(f"--{m}", action="store_true")
    return ap
