"""What both output checks share: the command line (SEGMIX_EXE SOURCE_DIR WORK_DIR, the work
directory made current) and the collection of failed checks, reported together at the end."""
import os
import sys

exe, source, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
os.chdir(work)
failures = []


def check(ok, what):
    """Record (and print) a failed check; the script goes on to report every failure."""
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def finish(what):
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print(f"all {what} checks passed")
