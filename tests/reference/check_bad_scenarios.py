#!/usr/bin/python3
"""Every scenario in the folder is wrong in one way, said on its first line:
'# expect line N: fragment'. `tribodem check` must exit with code 2 (an input
error, never a crash), name the file and the line N, and say the fragment.

Lines after it may say how to run the case:
  '# args: A B ...'      the arguments after `tribodem check` instead of the file
                         ({folder} stands for this folder), e.g. a --set or /dev/zero
  '# address space: N'   run under an address-space limit of N GiB (ulimit -v)
In '# expect OTHER line N', OTHER is a file of the folder or an absolute path;
'--set ...' is the command-line argument itself (its messages name it)."""
import os
import re
import resource
import shlex
import subprocess
import sys

exe, folder = sys.argv[1], sys.argv[2]
passed = failed = 0
for name in sorted(f for f in os.listdir(folder) if f.endswith(".toml")):
    path = os.path.join(folder, name)
    if not os.path.isfile(path):
        continue  # data for a case of the folder (a folder given as the scenario)
    with open(path, "rb") as f:
        head = [f.readline().decode("utf-8", "replace").strip() for _ in range(3)]
    # '# expect line N: fragment' (in this file) or '# expect OTHER line N: fragment' (a CSV it loads)
    m = re.match(r"# expect (?:(\S+|--set \S+) )?line (\d+): (.*)", head[0])
    if not m:
        print(f"FAIL {name}: no '# expect line N: ...' header")
        failed += 1
        continue
    other, line, fragment = m.group(1), int(m.group(2)), m.group(3)
    args, limit = [path], None
    for h in head[1:]:
        if h.startswith("# args: "):
            args = [a.replace("{folder}", folder) for a in shlex.split(h[len("# args: "):])]
        elif h.startswith("# address space: "):
            limit = int(float(h[len("# address space: "):]) * 2**30)
    if limit and "ASAN_OPTIONS" in os.environ:
        print(f"skip {name}: a sanitized program's shadow memory does not fit an address-space limit")
        passed += 1
        continue
    named = other.replace("{folder}", folder) if other and (other.startswith("--set") or "{folder}" in other) \
        else os.path.join(folder, other) if other else path
    preexec = (lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit))) if limit else None
    try:
        r = subprocess.run([exe, "check", *args], capture_output=True, text=True, errors="replace", timeout=60,
                           preexec_fn=preexec)
    except subprocess.TimeoutExpired:
        print(f"FAIL {name}: still running after 60 s")
        failed += 1
        continue
    where = f"{named}:{line}:" if line > 0 else f"{named}:"
    ok = r.returncode == 2 and where in r.stderr and fragment in r.stderr
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"FAIL {name}: exit {r.returncode}, wanted 2 with '{where}' and '{fragment}'\n  stderr: {r.stderr.strip()[:2000]}")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
