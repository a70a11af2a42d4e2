#!/usr/bin/env python3
"""The repository stands alone: no path outside it, no tracker's issue numbers, no reference to
a file of the repository that does not exist.

Over src/, include/, apps/, python/, docs/, tests/, bench/, scripts/, .ci/ and the top-level
README.md and CMakeLists.txt: fails on
`../shared`, `shared/spec` or `shared/<folder>/` (the specs' folder beside a checkout, which a
user of the repository does not have), on "issue N" (a tracker that is not in the repository:
say what and why instead), and on a path written in backticks or after "see" that names a
folder of the repository (src/, include/, tests/, docs/, apps/, python/, scripts/, bench/,
cmake/, examples/) and does not exist. Prints each finding as file:line: what; exits 1 on any.
"""
import pathlib
import re
import subprocess
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
scanned = ("src", "include", "apps", "python", "docs", "README.md", "tests", "bench", "scripts", ".ci", "CMakeLists.txt")
files = subprocess.check_output(["git", "-C", str(root), "ls-files", *scanned], text=True).split()
files = [f for f in files if f.endswith((".hpp", ".cpp", ".h", ".py", ".pyi", ".md", ".txt", ".cmake", ".js", ".css", ".sh", "run"))
         and f != "tests/check_docs.py"]  # this file names what it looks for
outside = re.compile(r"\.\./(?:shared|iscwsa|geomag|examples|realdata|paper|spec)\b|shared/spec|\bshared/(?:examples|geomag|iscwsa|paper|realdata|hooks)\b")
issue = re.compile(r"\b[Ii]ssues? #?\d+")
folders = ("src", "include", "tests", "docs", "apps", "python", "scripts", "bench", "cmake", "examples")
path = re.compile(r"(?<![\w./$-])((?:%s)/[\w./*-]*[\w*])" % "|".join(folders))
findings = []
for f in files:
    for n, line in enumerate((root / f).read_text(errors="replace").splitlines(), 1):
        if outside.search(line):
            findings.append(f"{f}:{n}: a path outside the repository: {outside.search(line).group(0)}")
        if issue.search(line):
            findings.append(f"{f}:{n}: an issue number ({issue.search(line).group(0)}): say what and why instead")
        for m in path.finditer(line):
            p = m.group(1).rstrip(".")
            if any(part.isupper() for part in p.split("/")):
                continue  # a placeholder: src/LAYER
            bases = (root, (root / f).parent)  # from the top, or from the file's own folder
            if "*" in p:
                if not any(list(b.glob(p)) for b in bases):
                    findings.append(f"{f}:{n}: no file matches {p}")
            elif not any((b / p).exists() for b in bases):
                findings.append(f"{f}:{n}: {p} does not exist")
for x in findings:
    print(x)
print(f"{len(files)} files checked, {len(findings)} findings")
sys.exit(1 if findings else 0)
