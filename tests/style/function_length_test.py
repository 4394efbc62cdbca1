#!/usr/bin/env python3
"""No function outside tests/ and bench/ over 100 lines (the project's rule).

   function_length_test.py SOURCE_DIR
   function_length_test.py --self-test   (the measure itself, on planted functions)

Reads every .cpp/.hpp of the source tree (not tests/, bench/, build trees, examples'
build), strips comments and string literals, and measures each function body: a brace
block whose enclosing blocks are all scopes (namespace, class, struct, enum, extern).
Lines counted: from the line of its opening brace to the line of its closing one. The
parameter table (core/scenario_schema.cpp, params()) is data and exempt. Exit 1 naming
each function over the limit, with its file, line and length.
"""
import os
import re
import sys

LIMIT = 100
EXEMPT = {("core/scenario_schema.cpp", "params()")}
SKIP_TOP = {"tests", "bench", ".git", "build"}
SCOPE = re.compile(r"^\s*(template\s*<[^>]*>\s*)?(namespace|class|struct|enum|union|extern)\b")


def strip(text):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    text = re.sub(r'R"(\w*)\((.*?)\)\1"', lambda m: '""' + "\n" * m.group(0).count("\n"), text, flags=re.S)
    out = []
    for line in text.split("\n"):
        line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
        line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
        out.append(line.split("//")[0])
    return out


def functions(lines):
    """(first line, length, header) of each function body."""
    stack, found = [], []
    previous = ""  # the last non-blank line before this one
    for i, s in enumerate(lines):
        seg = ""  # what precedes this brace on its line, since the last brace or ';'
        for ch in s:
            if ch == "{":
                head = seg if seg.strip() else previous  # a brace alone on its line: the line before
                scope = bool(SCOPE.match(head)) or bool(re.search(r"\b(class|struct|namespace|enum)\b[^;()]*$", head))
                stack.append(("scope" if scope else "block", i, head.strip()))
                seg = ""
            elif ch in ";":
                seg = ""
            elif ch != "}":
                seg += ch
            if ch == "}" and stack:
                kind, start, name = stack.pop()
                if kind == "block" and all(k[0] == "scope" for k in stack):
                    found.append((start, i - start, name))
                seg = ""
        if s.strip():
            previous = s
    return found


def main():
    root = os.path.abspath(sys.argv[1])
    bad, files = [], 0
    for d, dirs, names in os.walk(root):
        rel = os.path.relpath(d, root)
        top = rel.split(os.sep)[0]
        if top in SKIP_TOP or top.startswith("build") or "build" in rel.split(os.sep)[1:]:
            dirs[:] = []
            continue
        for n in names:
            if not n.endswith((".cpp", ".hpp")):
                continue
            path = os.path.join(d, n)
            relp = os.path.relpath(path, root)
            files += 1
            with open(path, errors="replace") as f:
                lines = strip(f.read())
            for start, length, head in functions(lines):
                name = head
                short = re.sub(r"^.*?(\w+\s*\()", r"\1", name)
                if length > LIMIT and not any(relp == e[0] and e[1].split("(")[0] in short for e in EXEMPT):
                    bad.append(f"{relp}:{start + 1}: {length} lines: {name[:80]}")
    if files < 50:
        print(f"FAIL: only {files} source files found under {root}")
        return 1
    for b in bad:
        print(f"FAIL: {b} (limit {LIMIT}: split it)")
    print(f"{files} files, {len(bad)} function(s) over {LIMIT} lines")
    return 1 if bad else 0


def self_test():
    """The measure finds what it must, whatever the brace style, and nothing else."""
    body = lambda n: ["  x += 1;"] * n
    cases = {
        "K&R": (["namespace a {", "int f(int x) {"] + body(101) + ["}", "}"], [("int f(int x)", 102)]),
        "one line": (["namespace a { int f(int x) {"] + body(101) + ["} }"], [("int f(int x)", 102)]),
        "Allman in a struct": (["namespace a", "{", "struct S", "{", "  int f(int x)", "  {"] + body(101)
                               + ["  }", "};", "}"], [("int f(int x)", 102)]),
        "a lambda inside counts for its function": (["int f() {", "  auto g = [] {"] + body(101) + ["  };", "}"],
                                                    [("int f()", 104)]),
        "two short ones": (["int f() {"] + body(50) + ["}", "int g() {"] + body(50) + ["}"],
                           [("int f()", 51), ("int g()", 51)]),
    }
    failed = 0
    for what, (lines, want) in cases.items():
        got = [(name, length) for _, length, name in functions(strip("\n".join(lines)))]
        if got != want:
            print(f"FAIL: {what}: found {got}, want {want}")
            failed += 1
    print(f"{len(cases)} planted cases, {failed} wrong")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(self_test() if sys.argv[1:] == ["--self-test"] else main())
