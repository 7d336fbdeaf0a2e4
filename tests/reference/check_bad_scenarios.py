#!/usr/bin/python3
"""Every scenario in the folder is wrong in one way, said on its first line:
'# expect line N: fragment'. `tribodem check` must exit with code 2 (an input
error, never a crash), name the file and the line N, and say the fragment."""
import os
import re
import subprocess
import sys

exe, folder = sys.argv[1], sys.argv[2]
passed = failed = 0
for name in sorted(os.listdir(folder)):
    path = os.path.join(folder, name)
    with open(path, "rb") as f:
        first = f.readline().decode("utf-8", "replace")
    m = re.match(r"# expect line (\d+): (.*)", first.strip())
    if not m:
        print(f"FAIL {name}: no '# expect line N: ...' header")
        failed += 1
        continue
    line, fragment = int(m.group(1)), m.group(2)
    r = subprocess.run([exe, "check", path], capture_output=True, text=True, errors="replace", timeout=60)
    where = f"{path}:{line}:" if line > 0 else f"{path}:"
    ok = r.returncode == 2 and where in r.stderr and fragment in r.stderr
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"FAIL {name}: exit {r.returncode}, wanted 2 with '{where}' and '{fragment}'\n  stderr: {r.stderr.strip()}")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
