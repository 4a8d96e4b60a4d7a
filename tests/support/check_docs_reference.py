#!/usr/bin/python3
"""Fails (exit 1) if a tracked docs/*.md or README.md speaks of a "session" (the word or its plural,
case-insensitive, whole word). The docs are a reference for readers outside the team: a section
states what is true now, with the measurement, the command and the commit (or a date), not the
work session it came from (issue 21, item 6).

    check_docs_reference.py REPO            the tracked docs/*.md and README.md of REPO
    check_docs_reference.py REPO FILE...    the named files instead (to test the check itself)
"""
import re
import subprocess
import sys

# Written split so that this file does not match itself if it is ever checked too.
PATTERN = re.compile(r"\b" + "ses" + r"sions?\b", re.IGNORECASE)


def tracked_docs(repo):
    out = subprocess.run(["git", "-C", repo, "ls-files", "-z", "--", "docs/*.md", "README.md"],
                         check=True, capture_output=True, text=True).stdout
    return [f"{repo}/{name}" for name in out.split("\0") if name]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    repo = sys.argv[1]
    files = sys.argv[2:] or tracked_docs(repo)
    found = []
    for path in files:
        with open(path, encoding="utf-8") as f:
            for n, line in enumerate(f, 1):
                if PATTERN.search(line):
                    found.append(f"{path}:{n}: {line.strip()[:120]}")
    if found:
        print(f"{len(found)} lines of the docs speak of work sessions (name the commit or the date "
              "instead):\n  " + "\n  ".join(found))
        sys.exit(1)
    print(f"no work session named in {len(files)} docs files")


if __name__ == "__main__":
    main()
