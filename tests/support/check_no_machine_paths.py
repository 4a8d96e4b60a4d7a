#!/usr/bin/python3
"""Fails (exit 1) if a tracked file of the repository names a machine's absolute path: a
developer's work tree or home directory, spelled out from the file system's root. Scripts and docs
find the reference data by option (--data, MLSPH_REFERENCE_DATA, default ../shared/data).

    check_no_machine_paths.py REPO
"""
import re
import subprocess
import sys

# Written split so that this file does not match itself.
PATTERN = re.compile("(?<![\\w.])/(" + "|".join(["wo" + "rk", "ho" + "me", "ro" + "ot", "Us" + "ers"])
                     + ")/")


def main():
    repo = sys.argv[1]
    files = subprocess.run(["git", "-C", repo, "ls-files", "-z"], check=True, capture_output=True,
                           text=True).stdout.split("\0")
    found = []
    for name in filter(None, files):
        try:
            with open(f"{repo}/{name}", encoding="utf-8") as f:
                for n, line in enumerate(f, 1):
                    if PATTERN.search(line):
                        found.append(f"{name}:{n}: {line.strip()[:120]}")
        except (UnicodeDecodeError, IsADirectoryError, FileNotFoundError):
            continue  # binary files (figures, HDF5 samples), submodule entries
    if found:
        print("absolute paths of a machine in the repository:\n  " + "\n  ".join(found))
        sys.exit(1)
    print(f"no machine's absolute path in {len(files) - 1} tracked files")


if __name__ == "__main__":
    main()
