#!/usr/bin/env python3
"""The figures table of docs/exercises.md, from the validation tests' own output (their gtest XML):

    build/tests/validation_tests --gtest_filter='*ShippedGaming*' --gtest_output=xml:gaming.xml
    build/tests/validation_tests --gtest_filter='Exercises/PerturbedGrid.*' --gtest_output=xml:grid.xml
    scripts/exercise_table.py gaming.xml grid.xml

Each ShippedGaming case records its `score` ("SCORE REASON"); each PerturbedGrid case records one
property per perturbed run ("KIND" or "pullback@SITE": "SCORE REASON") and `passed` ("N of M").
Prints one markdown row per exercise: its perturbation pass rate and every gaming script's score.
Either file may be left out (its columns then read "not run").

The exercise table of docs/exercises.md (expert | novices | gaming) is held to the runs' figures:

    build/tests/app_tests --gtest_filter='Exercises/Shipped*:Exercises/GatedGaming.*' --gtest_output=xml:app.xml
    scripts/exercise_table.py --check docs/exercises.md app.xml [gaming.xml]

prints every figure of the table that a run in the XML gives otherwise (the expert's `expert`, a
novice's or gaming script's `score`, one decimal) and exits 1 if there is one; ctest holds the
expert's figure itself (ShippedExpert.PassesWithinItsEconomy, tests/app/docs_table.h). Novices
and the gated gaming script in ctest stop at their first critical error: a figure the docs took
from a run to the end may differ there, and is named, not hidden."""
import re
import sys
import xml.etree.ElementTree as ET
from collections import defaultdict


def cases(path):
    for tc in ET.parse(path).getroot().iter("testcase"):
        props = {p.get("name"): p.get("value") for p in tc.iter("property")}
        for k in ("expert", "score"):  # older gtest writes properties as attributes
            if tc.get(k) is not None:
                props.setdefault(k, tc.get(k))
        failed = tc.find("failure") is not None
        yield tc.get("name"), tc.get("value_param") or "", props, failed


def short(v):
    score, _, why = v.partition(" ")
    return f"{float(score):.1f}".rstrip("0").rstrip(".") + (f" ({why})" if why else "")


def main(paths):
    gaming, grid = defaultdict(list), {}
    for path in paths:
        for name, param, props, failed in cases(path):
            if "ShippedGaming" in path or name.startswith("Fails/"):
                exercise, _, kind = param.partition(" ")
                if "score" in props:
                    gaming[exercise].append(f"{kind} {short(props['score'])}" + (" **FAILS ITS TEST**" if failed else ""))
            elif name.startswith("AtLeast80PercentPass/"):
                exercise = param.strip('"')
                runs = {k: v for k, v in props.items() if k != "passed"}
                worst = [f"{k} {short(v)}" for k, v in runs.items() if not v.startswith("100")]
                passed = props.get("passed", "?")
                n, _, m = passed.partition(" of ")
                rate = f"{100 * int(n) / int(m):.0f} %" if n.isdigit() and m.isdigit() and int(m) else "?"
                grid[exercise] = f"{passed} ({rate})" + ("; below 100: " + ", ".join(worst) if worst else "")
    print("| exercise | perturbed experts passing | gaming scripts (score, fails on) |")
    print("|---|---|---|")
    for exercise in sorted(set(gaming) | set(grid)):
        print(f"| {exercise} | {grid.get(exercise, 'not run')} | {'; '.join(sorted(gaming[exercise])) or 'not run'} |")


def figure(v):
    return f"{float(v):.1f}".removesuffix(".0")


def strip_parens(cell):
    out, depth = "", 0
    for c in cell:
        depth += c == "("
        if depth == 0:
            out += c
        depth -= c == ")"
    return out


def docs_rows(path):
    """exercise -> (line, expert, {novice: figure}, {gaming: figure}) of the table in `path`"""
    rows, in_table = {}, False
    for n, line in enumerate(open(path, encoding="utf-8"), 1):
        if line.startswith("## "):
            in_table = line.strip() == "## The exercise table"
        m = re.match(r"^\| ([a-z0-9-]+) \(v\d+\) \| ([^|]*) \| ([^|]*) \| ([^|]*) \|\s*$", line)
        if in_table and m:
            entries = lambda cell, sep: dict(e.split()[:2] for e in strip_parens(cell).split(sep) if len(e.split()) >= 2)
            rows[m[1]] = (n, m[2].split()[0], entries(m[3], ","), entries(m[4], ";"))
    return rows


def check(doc, paths):
    rows, bad, seen = docs_rows(doc), 0, 0
    for path in paths:
        for tc in ET.parse(path).getroot().iter("testcase"):
            name = (tc.get("classname") or "") + "." + (tc.get("name") or "")
            param = (tc.get("value_param") or "").strip('"')
            props = {p.get("name"): p.get("value") for p in tc.iter("property")}
            exercise, _, script = param.partition(" ")
            if exercise not in rows:
                continue
            line, expert, novices, gaming = rows[exercise]
            if "ShippedExpert" in name and "expert" in props:
                want, got, what = expert, figure(props["expert"]), "expert"
            elif "score" in props and script and "ShippedNovice" in name:
                want, got, what = novices.get(script), figure(props["score"].split()[0]), "novice " + script
            elif "score" in props and script and "Gaming" in name:
                want, got, what = gaming.get(script), figure(props["score"].split()[0]), "gaming " + script
            else:
                continue
            seen += 1
            if want != got:
                bad += 1
                print(f"{doc}:{line}: {exercise} {what}: the table says {want}, the run ({path}) {got}")
    print(f"{seen} figures compared, {bad} differ")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    if sys.argv[1] == "--check":
        if len(sys.argv) < 4:
            sys.exit(__doc__)
        sys.exit(check(sys.argv[2], sys.argv[3:]))
    main(sys.argv[1:])
