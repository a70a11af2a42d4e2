#!/usr/bin/env python3
"""No function longer than 70 lines (the body between its braces) in src/, include/, apps/ and
python/src/: a longer one does several things and is split into named steps.

A function is a line at namespace or class level (indented by at most four spaces) that ends in
'{' after a ')' (a signature: not a control statement, not a constructor's initializer line),
up to the line at its indentation that closes it: a heuristic, not a parser, which finds what a
reader would call a long function in this tree's style (clang-format's). Prints each finding as file:line:
name (N lines); exits 1 on any."""
import pathlib
import re
import sys

LIMIT = 70
root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
signature = re.compile(r"^( {0,4})(?=[^\s:,])(?!(?:if|for|while|switch|catch|do|else|return|namespace|class|struct|enum)\b)"
                       r"[\w:<>,~*&\[\] ]*?(\w+)\s*\((?!.*=\s*\[).*\)[^;]*\{\s*$")
findings, checked = [], 0
for base in ("src", "include", "apps", "python/src"):
    for f in sorted((root / base).rglob("*.[ch]pp")):
        checked += 1
        lines = f.read_text(encoding="utf-8").splitlines()
        i = 0
        while i < len(lines):
            m = signature.match(lines[i])
            if not m:
                i += 1
                continue
            indent = m.group(1)
            end = i + 1
            while end < len(lines) and not re.match(rf"^{indent}\}}", lines[end]):
                end += 1
            if end - i - 1 > LIMIT:
                findings.append(f"{f.relative_to(root)}:{i + 1}: {m.group(2)} ({end - i - 1} lines)")
            i = end + 1
for x in findings:
    print(x)
print(f"{checked} files checked, {len(findings)} functions over {LIMIT} lines")
sys.exit(1 if findings else 0)
