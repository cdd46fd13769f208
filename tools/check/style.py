#!/usr/bin/env python3
"""Style check of what a change touches, run by `./exs2d test`.

Formatting: every C++ line changed since the base commit must be as clang-format-14 writes it with the
repository's .clang-format (git clang-format, changed lines only: untouched code is never reflowed).
Lint: clang-tidy-14 with the repository's .clang-tidy on the changed lines of every changed .cc/.h file, using
the build's compile_commands.json (a header's lines are checked through the .cc files that include it).

The base is, in order: --base, $EXS2D_CHECK_BASE, the commit named in tools/check/base-commit. A base that is
not in the clone (a shallow CI checkout) is an error saying so. Exit status 0 when clean, 1 with every finding
and the command that fixes formatting, 2 for a usage or environment error.

  tools/check/style.py --build-dir build [--base REV] [--jobs N]
"""
import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CPP = re.compile(r".*\.(cc|h)$")
SKIP = ("third_party/", "build/")


def git(*args, check=True):
    result = subprocess.run(["git", "-C", ROOT, *args], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise RuntimeError(f"git {' '.join(args)}: {result.stderr.strip()}")
    return result.stdout


def fail(message, code=2):
    print(f"[style] error: {message}", file=sys.stderr)
    sys.exit(code)


def resolve_base(requested):
    base = requested or os.environ.get("EXS2D_CHECK_BASE", "")
    if not base:
        with open(os.path.join(ROOT, "tools/check/base-commit")) as f:
            base = f.read().split()[0]
    if subprocess.run(["git", "-C", ROOT, "cat-file", "-e", f"{base}^{{commit}}"], capture_output=True).returncode:
        fail(f"base commit {base} is not in this clone (shallow checkout?); fetch the history or set "
             "EXS2D_CHECK_BASE to a commit that is")
    return base


def changed_files(base):
    tracked = git("diff", "--name-only", "--diff-filter=ACMR", base, "--").split()
    untracked = git("ls-files", "--others", "--exclude-standard").split()
    files = sorted(set(f for f in tracked + untracked if CPP.match(f) and not f.startswith(SKIP)))
    return [f for f in files if os.path.isfile(os.path.join(ROOT, f))], set(untracked)


def changed_lines(base, path, untracked):
    """1-based inclusive [first, last] ranges of the lines the change adds or edits in `path`."""
    if path in untracked:
        with open(os.path.join(ROOT, path), errors="replace") as f:
            return [[1, max(1, sum(1 for _ in f))]]
    ranges = []
    for line in git("diff", "-U0", base, "--", path).splitlines():
        m = re.match(r"^@@ -\S+ \+(\d+)(?:,(\d+))? @@", line)
        if m:
            start, count = int(m.group(1)), int(m.group(2) or "1")
            if count > 0:
                ranges.append([start, start + count - 1])
    return ranges


def check_format(base, files, untracked):
    problems = []
    tracked = [f for f in files if f not in untracked]
    if tracked:
        result = subprocess.run(["git-clang-format-14", "--binary", "clang-format-14", "--diff", "--extensions",
                                 "cc,h", base, "--", *tracked], cwd=ROOT, capture_output=True, text=True)
        out = result.stdout.strip()
        if result.returncode not in (0, 1) and not out:
            fail(f"git-clang-format-14 failed: {result.stderr.strip()}")
        if out and "no modified files to format" not in out and "did not modify any files" not in out:
            problems.append(out)
    for f in sorted(set(files) & untracked):
        result = subprocess.run(["clang-format-14", "--dry-run", "--Werror", f], cwd=ROOT, capture_output=True,
                                text=True)
        if result.returncode:
            problems.append(result.stderr.strip())
    return problems


def check_tidy(base, files, untracked, build_dir, jobs):
    database = os.path.join(build_dir, "compile_commands.json")
    if not os.path.isfile(database):
        fail(f"{database} is missing: build first (cmake exports it)")
    with open(database) as f:
        compiled = {os.path.realpath(entry["file"]) for entry in json.load(f)}
    line_filter = []
    for path in files:
        ranges = changed_lines(base, path, untracked)
        if ranges:
            line_filter.append({"name": os.path.realpath(os.path.join(ROOT, path)), "lines": ranges})
    if not line_filter:
        return []
    headers = [f for f in files if f.endswith(".h")]
    sources = {os.path.realpath(os.path.join(ROOT, f)) for f in files if f.endswith(".cc")}
    # A changed header is checked through every compiled file beside it that includes it.
    for header in headers:
        name = os.path.basename(header)
        folder = os.path.realpath(os.path.join(ROOT, os.path.dirname(header)))
        for source in compiled:
            if source.startswith(folder + os.sep) and source.endswith(".cc"):
                with open(source, errors="replace") as f:
                    if f'/{name}"' in f.read():
                        sources.add(source)
    sources = sorted(s for s in sources if s in compiled)
    filter_json = json.dumps(line_filter)

    def tidy(source):
        result = subprocess.run(["clang-tidy-14", "-p", build_dir, "--quiet", f"--line-filter={filter_json}",
                                 source], cwd=ROOT, capture_output=True, text=True)
        findings = [l for l in result.stdout.splitlines() if re.search(r": (warning|error):", l)]
        return source, result.returncode, findings, result.stdout

    problems = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for source, code, findings, out in pool.map(tidy, sources):
            if code != 0 or findings:
                problems.append(out.strip() or f"clang-tidy-14 exited {code} on {source}")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    parser.add_argument("--base", default="")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--no-tidy", action="store_true", help="formatting only")
    args = parser.parse_args()
    for tool in ("git-clang-format-14", "clang-format-14", "clang-tidy-14"):
        if shutil.which(tool) is None:
            fail(f"{tool} is not installed (tools/debian-packages.txt lists it)")
    base = resolve_base(args.base)
    files, untracked = changed_files(base)
    print(f"[style] {len(files)} changed C++ files since {base[:12]}")
    problems = check_format(base, files, untracked)
    if problems:
        print("[style] formatting differs from .clang-format on changed lines:\n" + "\n".join(problems))
        print(f"[style] fix: git add -A && git clang-format-14 --binary clang-format-14 {base[:12]}")
    lint = [] if args.no_tidy else check_tidy(base, files, untracked, os.path.abspath(args.build_dir),
                                              max(1, args.jobs))
    if lint:
        print("[style] clang-tidy (.clang-tidy) findings on changed lines:\n" + "\n\n".join(lint))
    if problems or lint:
        sys.exit(1)
    print("[style] clean")


if __name__ == "__main__":
    try:
        main()
    except RuntimeError as error:
        fail(str(error))
