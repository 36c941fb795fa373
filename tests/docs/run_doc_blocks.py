#!/usr/bin/python3
"""Runs the shell blocks of the docs as written, so that a documented command cannot drift (docs/testing-docs.md).

usage: /usr/bin/python3 tests/docs/run_doc_blocks.py --build BUILD_DIR [--jobs N] [--list] [DOC.md ...]

Without DOC arguments it takes README.md and every docs/*.md. Each doc runs in its own scratch copy of the
repository (the files `git ls-files` names, or the whole tree without build/ and .git when there is no git),
with `build/release` in the copy a symbolic link to BUILD_DIR; the blocks of one doc run in order in the
same copy, docs in parallel (--jobs). Conventions, in the Markdown:

  ```sh / ```bash   run with `bash -e -o pipefail` from the copy's root; must exit 0 (or the `exit N` given)
  ```console        `$ COMMAND` lines (a trailing backslash continues one) are run one by one; the lines
                    under a command are lines its output (stdout and stderr) must contain, in this order,
                    others between them allowed; `...` inside a line matches any text, blank lines and a
                    line of `...` alone match nothing in particular
  ```python         the page's python blocks run in order as one `/usr/bin/python3` session (later blocks use
                    what earlier ones defined), with PYTHONPATH=build/release/python; it must exit 0
  ```text, others   not run; a `text` (or unlabelled) block that holds a command line must be marked skip
  <!-- docs-test: skip (REASON) -->       on the line before a block: not run; the reason is mandatory
  <!-- docs-test: exit N -->               the block's (or each console command's) expected exit code
  <!-- docs-test: timeout SECONDS -->      default 120; directives combine: `exit 2, timeout 30`

A command in a run block names the program as `build/release/bin/screwprop`, never a bare `screwprop`.
Exit code 0 when every block passed; 1 with one line per failure, naming the doc, the line and the reason.
"""
import argparse
import concurrent.futures
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RUN_LANGUAGES = {"sh", "bash", "shell", "console"}
FENCE = re.compile(r"^(\s*)(```+|~~~+)\s*([\w+-]*)")
DIRECTIVE = re.compile(r"^\s*<!--\s*docs-test:(.*?)-->\s*$")
# A line that runs something the project documents; outside a run block it must be marked skip.
COMMAND = re.compile(r"^\s*(\$\s+)?(build/release/bin/|screwprop\s|bash scripts/|/usr/bin/python3\s|"
                     r"PYTHONPATH=|taskset\s|cmake\s|ctest\s|sbatch\s|srun\s)")
BARE_PROGRAM = re.compile(r"^\s*(\$\s+)?screwprop(\s|$)")


class Block:
    def __init__(self, doc, line, language, body, directives, errors):
        self.doc, self.line, self.language, self.body = doc, line, language, body
        self.skip = directives.get("skip")
        self.exit = directives.get("exit", 0)
        self.timeout = directives.get("timeout", 120)
        self.errors = errors  # problems of the markup itself

    def where(self):
        return f"{os.path.relpath(self.doc, ROOT)}:{self.line}"


def parse_directives(text):
    """`skip (reason)`, `exit N`, `timeout S`, comma-separated -> (dict, [errors])."""
    found, errors = {}, []
    for part in re.split(r",\s*(?![^()]*\))", text.strip()):
        part = part.strip()
        m = re.fullmatch(r"skip\s*(?:\((.*)\))?", part)
        if m:
            if not (m.group(1) or "").strip():
                errors.append("`docs-test: skip` needs a reason: `<!-- docs-test: skip (why it cannot run) -->`")
            found["skip"] = (m.group(1) or "").strip() or "?"
        elif re.fullmatch(r"exit\s+\d+", part):
            found["exit"] = int(part.split()[1])
        elif re.fullmatch(r"timeout\s+\d+", part):
            found["timeout"] = int(part.split()[1])
        else:
            errors.append(f"unknown docs-test directive `{part}` (skip (REASON), exit N, timeout S)")
    return found, errors


def parse(doc):
    """Every fenced block of the doc, and the command lines written outside any fence (indented blocks)."""
    lines = open(doc, encoding="utf-8").read().split("\n")
    blocks, loose = [], []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            if lines[i].startswith("    ") and COMMAND.match(lines[i]) and (i == 0 or not lines[i - 1].strip()
                                                                           or COMMAND.match(lines[i - 1])):
                loose.append(i + 1)
            i += 1
            continue
        indent, fence, language = m.group(1), m.group(2), m.group(3).lower()
        j = i + 1
        while j < len(lines) and not re.match(r"^\s*" + re.escape(fence[0]) + "{" + str(len(fence)) + r",}\s*$",
                                              lines[j]):
            j += 1
        body = [ln[len(indent):] if ln.startswith(indent) else ln.lstrip() for ln in lines[i + 1:j]]
        k = i - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        directives, errors = {}, []
        if k >= 0 and DIRECTIVE.match(lines[k]):
            directives, errors = parse_directives(DIRECTIVE.match(lines[k]).group(1))
        blocks.append(Block(doc, i + 1, language, body, directives, errors))
        i = j + 1
    return blocks, loose


def commands_of_console(body):
    """[(command, [expected lines], line offset)] of a console block."""
    out, i = [], 0
    while i < len(body):
        if not body[i].startswith("$ "):
            if body[i].strip():
                return None  # output before any command
            i += 1
            continue
        start, command = i, body[i][2:]
        while command.endswith("\\") and i + 1 < len(body):
            i += 1
            command += "\n" + body[i]
        expected = []
        i += 1
        while i < len(body) and not body[i].startswith("$ "):
            expected.append(body[i])
            i += 1
        out.append((command, expected, start))
    return out


def line_pattern(expected):
    """`...` matches any text, a run of blanks any run of blanks; the rest literally; the whole line."""
    parts = [re.sub(r"\\\s+|\s+", r"\\s+", re.escape(p).replace(r"\ ", " ")) for p in expected.strip().split("...")]
    return re.compile(r"\s*" + ".*".join(parts) + r"\s*")


def missing_lines(expected, output):
    """The first expected line that the output does not contain in order, or None."""
    lines = output.split("\n")
    at = 0
    for want in expected:
        if not want.strip() or want.strip() == "...":
            continue
        pattern = line_pattern(want)
        while at < len(lines) and not pattern.fullmatch(lines[at]):
            at += 1
        if at == len(lines):
            return want
        at += 1
    return None


def run(command, cwd, timeout):
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    try:
        p = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", command], cwd=cwd, env=env, timeout=timeout,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace")
        return p.returncode, p.stdout
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        return None, out


def tail(text, n=15):
    return "\n".join("      | " + ln for ln in text.rstrip().split("\n")[-n:])


def check_markup(block):
    """Problems of a block's markup: unmarked commands outside run blocks, bare `screwprop`, bad directives."""
    problems = list(block.errors)
    runs = block.language in RUN_LANGUAGES
    if not runs and not block.skip and any(COMMAND.match(ln) for ln in block.body):
        problems.append(f"a ```{block.language or '(none)'} block holds a command line: fence it as ```sh or "
                        "```console to run it, or mark it `<!-- docs-test: skip (why) -->`")
    if runs and not block.skip:
        for n, ln in enumerate(block.body):
            if BARE_PROGRAM.match(ln):
                problems.append(f"line {block.line + 1 + n}: write `build/release/bin/screwprop`, "
                                "run from the repository root, not a bare `screwprop`")
        if block.language == "console" and commands_of_console(block.body) is None:
            problems.append("a ```console block starts with output: its commands are `$ ` lines")
    return problems


def python_session(blocks):
    """One block that runs the page's python blocks in order in one interpreter, each announcing its line so
    that a failure names the block it happened in."""
    script = "\n".join(f"print('@@docs-test block {b.line}', flush=True)\n" + "\n".join(b.body) for b in blocks)
    session = Block(blocks[0].doc, blocks[0].line, "python", [], {"timeout": sum(b.timeout for b in blocks)}, [])
    session.script = script
    return session


def scratch_copy(build):
    """A temporary copy of the repository's files with build/release linked to the build tree."""
    top = tempfile.mkdtemp(prefix="screwprop-docs-")
    tree = os.path.join(top, "repo")
    try:
        names = subprocess.run(["git", "-C", ROOT, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                               check=True, capture_output=True).stdout.decode().split("\0")
        os.makedirs(tree)
        for name in filter(None, names):
            source = os.path.join(ROOT, name)
            if not os.path.isfile(source):
                continue  # deleted in the work tree
            target = os.path.join(tree, name)
            os.makedirs(os.path.dirname(target), exist_ok=True)
            shutil.copy2(source, target, follow_symlinks=False)
    except (OSError, subprocess.CalledProcessError):
        shutil.rmtree(tree, ignore_errors=True)
        shutil.copytree(ROOT, tree, symlinks=True, ignore=shutil.ignore_patterns(".git", "build"))
    os.makedirs(os.path.join(tree, "build"), exist_ok=True)
    os.symlink(os.path.abspath(build), os.path.join(tree, "build", "release"))
    return top, tree


def run_doc(doc, build):
    """(failures, report lines) of one doc: its blocks in order in one scratch copy."""
    blocks, loose = parse(doc)
    failures, report = [], []
    rel = os.path.relpath(doc, ROOT)
    for n in loose:
        failures.append(f"{rel}:{n}: an indented command line: fence it as ```sh (run) or ```text with "
                        "`<!-- docs-test: skip (why) -->`")
    for block in blocks:
        for problem in check_markup(block):
            failures.append(f"{block.where()}: {problem}")
    runnable = [b for b in blocks if b.language in RUN_LANGUAGES and not b.skip and not check_markup(b)]
    python = [b for b in blocks if b.language == "python" and not b.skip]
    if python:
        runnable.append(python_session(python))
    for b in blocks:
        if b.skip and (b.language in RUN_LANGUAGES or any(COMMAND.match(ln) for ln in b.body)):
            report.append(f"  skip {b.where()}: {b.skip}")
    if not runnable:
        return failures, report
    top, tree = scratch_copy(build)
    try:
        for block in runnable:
            started = time.monotonic()
            if block.language == "console":
                steps = [(c, e, block.line + 1 + o) for c, e, o in commands_of_console(block.body)]
            elif block.language == "python":
                with open(os.path.join(tree, ".docs_test_session.py"), "w") as f:
                    f.write(block.script)
                steps = [("PYTHONPATH=build/release/python /usr/bin/python3 .docs_test_session.py", [], block.line)]
            else:
                steps = [("\n".join(block.body), [], block.line)]
            for command, expected, line in steps:
                code, output = run(command, tree, block.timeout)
                announced = re.findall(r"^@@docs-test block (\d+)$", output, re.M)
                if block.language == "python" and announced:
                    line = int(announced[-1])  # the block the session was in when it stopped
                    output = re.sub(r"^@@docs-test block \d+\n", "", output, flags=re.M)
                where = f"{rel}:{line}"
                if code is None:
                    failures.append(f"{where}: timed out after {block.timeout} s\n{tail(output)}")
                elif code != block.exit:
                    failures.append(f"{where}: exit code {code}, the doc expects {block.exit}\n{tail(output)}")
                else:
                    missing = missing_lines(expected, output)
                    if missing is not None:
                        failures.append(f"{where}: the output has no line `{missing.strip()}` (in the doc's "
                                        f"order)\n{tail(output, 40)}")
            what = f"{block.language}" if block.language != "python" else "python, every block of the page in one session"
            report.append(f"  ran  {block.where()} ({what}) in {time.monotonic() - started:.1f} s")
    finally:
        shutil.rmtree(top, ignore_errors=True)
    return failures, report


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("docs", nargs="*", help="Markdown files (default: README.md and docs/*.md)")
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"),
                    help="the build tree whose bin/ and python/ the blocks run (default: build/release)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--list", action="store_true", help="list the blocks and what would happen to them")
    args = ap.parse_args()
    docs = [os.path.abspath(d) for d in args.docs] or (
        [os.path.join(ROOT, "README.md")] +
        sorted(os.path.join(ROOT, "docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".md")))
    if args.list:
        for doc in docs:
            for b in parse(doc)[0]:
                what = ("skip: " + b.skip) if b.skip else ("run" if b.language in RUN_LANGUAGES else "not run")
                print(f"{b.where()} ```{b.language}: {what}")
        return 0
    if not os.path.isfile(os.path.join(args.build, "bin", "screwprop")):
        sys.exit(f"run_doc_blocks: no {os.path.join(args.build, 'bin', 'screwprop')}: build the release preset")
    started = time.monotonic()
    failures = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for doc, (doc_failures, report) in zip(docs, pool.map(lambda d: run_doc(d, args.build), docs)):
            print(os.path.relpath(doc, ROOT) + ("" if report else ": no shell block"))
            for line in report:
                print(line)
            failures += doc_failures
    print(f"run_doc_blocks: {len(docs)} docs in {time.monotonic() - started:.1f} s, {len(failures)} failures")
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
