#!/usr/bin/env python3
"""Copies the result of the random-problem benchmark into docs/benchmarks.md.

    python3 scripts/embed_random_results.py

docs/benchmarks-random.md (written by scripts/bench-random.sh) holds the whole run; this puts
its header line (date, commit, machine) and its "## Result" section (the verdicts and the
table) at the end of the "## Random problems" section of docs/benchmarks.md, which
scripts/reproduce.sh writes, between the markers below (replacing the block if it is there). Both
scripts call it after writing their file, so either order leaves docs/benchmarks.md with
the latest run's table. Without docs/benchmarks-random.md it leaves the section as it is.
"""
import os
import re
import sys

BEGIN, END = "<!-- bench-random:begin -->", "<!-- bench-random:end -->"
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
random_md = os.path.join(root, "docs", "benchmarks-random.md")
bench_md = os.path.join(root, "docs", "benchmarks.md")
if not os.path.exists(random_md) or not os.path.exists(bench_md):
    sys.exit(0)

text = open(random_md).read()
measured = re.search(r"Measured on [^\n]*", text)
result = re.search(r"^## Result\n(.*?)(?=^## )", text, re.M | re.S)
if not result:
    sys.exit("embed_random_results.py: docs/benchmarks-random.md has no '## Result' section")
block = "\n".join([
    BEGIN,
    "From [benchmarks-random.md](benchmarks-random.md) (the method and the whole output). " +
    (measured.group(0) if measured else ""),
    "",
    result.group(1).strip(),
    END,
])

doc = open(bench_md).read()
if BEGIN in doc and END in doc:
    doc = doc[:doc.index(BEGIN)] + block + doc[doc.index(END) + len(END):]
else:
    m = re.search(r"^## Random problems\n(.*?)(?=^## |\Z)", doc, re.M | re.S)
    if not m:
        sys.exit("embed_random_results.py: docs/benchmarks.md has no '## Random problems' section")
    doc = doc[:m.end(1)].rstrip("\n") + "\n\n" + block + "\n\n" + doc[m.end(1):]
with open(bench_md, "w") as f:
    f.write(doc)
print("embed_random_results.py: docs/benchmarks.md has the random-problem results", file=sys.stderr)
