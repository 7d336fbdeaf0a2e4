"""The pass/fail bookkeeping of the whole-program checks: each check prints one
line, and finish() prints 'N passed, N failed' and sets the exit code."""
import sys


class Checks:
    def __init__(self):
        self.count = 0
        self.failures = []

    def __call__(self, cond, what):
        self.count += 1
        print(("ok   " if cond else "FAIL ") + what)
        if not cond:
            self.failures.append(what)

    def finish(self):
        print(f"{self.count - len(self.failures)} passed, {len(self.failures)} failed")
        sys.exit(1 if self.failures else 0)
