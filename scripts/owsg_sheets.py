#!/usr/bin/env python3
"""Writes the MWD sheets of the OWSG "Set A" tool-model workbook as CSV, cell for cell.

The workbook (ISCWSA/OWSG, "toolgroup-owsg-a-rev-5-1-08-oct-2020", an .xlsx) is read with
the standard library alone (an .xlsx is a zip of XML). Each sheet named on the command line
(default: the fixed-rig MWD sheets shipped in src/io/models/owsg-a/) becomes NAME.csv: every
row as the sheet has it, its header block (OWSG Prefix, Revision No, XCL Tortuosity, ...) in
the first columns and the term table beside it, each cell's stored value as it is (what a
spreadsheet's "save as CSV" at full precision gives). hddcal reads these files as they are.

usage: scripts/owsg_sheets.py WORKBOOK.xlsx OUT_DIR [SHEET ...]
"""
import csv
import re
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

MAIN = "http://schemas.openxmlformats.org/spreadsheetml/2006/main"
REL = "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
NS = {"m": MAIN}
SHIPPED = [
    "MWD+SRGM", "MWD+SRGM+SAG", "MWD+SRGM+AX", "MWD+SRGM+AX+SAG",
    "MWD+IFR1", "MWD+IFR1+AX", "MWD+IFR1+AX+SAG", "MWD+IFR1+SAG", "MWD+IFR1+MS", "MWD+IFR1+SAG+MS",
    "MWD+IFR2+SAG", "MWD+IFR2+AX+SAG", "MWD+IFR2+SAG+MS",
]


def column_index(ref):
    n = 0
    for ch in re.match(r"[A-Z]+", ref).group(0):
        n = n * 26 + ord(ch) - 64
    return n - 1


def cell_text(cell, shared):
    kind = cell.get("t")
    value = cell.find("m:v", NS)
    if kind == "s" and value is not None:
        return shared[int(value.text)]
    if kind == "inlineStr":
        return "".join(t.text or "" for t in cell.iter(f"{{{MAIN}}}t"))
    return value.text if value is not None else ""


def sheets(path):
    z = zipfile.ZipFile(path)
    shared = []
    if "xl/sharedStrings.xml" in z.namelist():
        for si in ET.fromstring(z.read("xl/sharedStrings.xml")).findall("m:si", NS):
            shared.append("".join(t.text or "" for t in si.iter(f"{{{MAIN}}}t")))
    rels = {r.get("Id"): r.get("Target") for r in ET.fromstring(z.read("xl/_rels/workbook.xml.rels"))}
    for sheet in ET.fromstring(z.read("xl/workbook.xml")).find("m:sheets", NS):
        target = rels[sheet.get(f"{{{REL}}}id")].lstrip("/")
        target = target if target.startswith("xl/") else "xl/" + target
        rows = []
        for row in ET.fromstring(z.read(target)).iter(f"{{{MAIN}}}row"):
            cells = {column_index(c.get("r")): cell_text(c, shared) for c in row.findall("m:c", NS)}
            if cells:
                rows.append([cells.get(i, "") for i in range(max(cells) + 1)])
        yield sheet.get("name"), rows


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out = Path(argv[2])
    wanted = argv[3:] or SHIPPED
    found = set()
    for name, rows in sheets(argv[1]):
        if name not in wanted:
            continue
        width = max(len(r) for r in rows)
        with open(out / f"{name}.csv", "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f, lineterminator="\n")
            for r in rows:
                w.writerow(r + [""] * (width - len(r)))
        found.add(name)
    missing = [n for n in wanted if n not in found]
    if missing:
        sys.exit(f"owsg_sheets.py: no sheet {', '.join(missing)} in {argv[1]}")


if __name__ == "__main__":
    main(sys.argv)
