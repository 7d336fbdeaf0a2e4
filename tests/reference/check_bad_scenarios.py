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
for name in sorted(f for f in os.listdir(folder) if f.endswith(".toml")):
    path = os.path.join(folder, name)
    with open(path, "rb") as f:
        first = f.readline().decode("utf-8", "replace")
    # '# expect line N: fragment' (in this file) or '# expect OTHER line N: fragment' (a CSV it loads)
    m = re.match(r"# expect (?:(\S+) )?line (\d+): (.*)", first.strip())
    if not m:
        if name.endswith(".csv"):
            continue  # data for a scenario of the folder
        print(f"FAIL {name}: no '# expect line N: ...' header")
        failed += 1
        continue
    other, line, fragment = m.group(1), int(m.group(2)), m.group(3)
    named = os.path.join(folder, other) if other else path
    r = subprocess.run([exe, "check", path], capture_output=True, text=True, errors="replace", timeout=60)
    where = f"{named}:{line}:" if line > 0 else f"{named}:"
    ok = r.returncode == 2 and where in r.stderr and fragment in r.stderr
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"FAIL {name}: exit {r.returncode}, wanted 2 with '{where}' and '{fragment}'\n  stderr: {r.stderr.strip()}")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
