#!/usr/bin/python3
"""links_test.py SOURCE_DIR: every relative link of the manual resolves (ctest docs.links).

Checks README.md and every docs/**/*.md: each Markdown link or image `[text](target)`
(and `<img src=...>`) whose target is not a URL must name a file or directory that
exists, relative to the page; a `#anchor` (alone, or after a .md file) must be a heading
of that page, made into an anchor as GitHub does (lower case, punctuation dropped,
spaces to hyphens, repeats numbered -1, -2, ...). Links inside code blocks and code
spans are not links. Also: README.md is at most 250 lines, and `make demo` and
`make test` appear in its first 40 lines. Prints every broken link; exit 1 if any.
"""
import os
import re
import sys

LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
IMG = re.compile(r"<img[^>]*\bsrc=\"([^\"]+)\"")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def strip_code(text, spans=True):
    """The text with code blocks blanked and (spans) code spans removed; lines kept."""
    out, fence = [], None
    for line in text.split("\n"):
        m = re.match(r"^\s*(```+|~~~+)", line)
        if fence:
            if m and m.group(1)[0] == fence[0] and len(m.group(1)) >= len(fence):
                fence = None
            out.append("")
            continue
        if m:
            fence = m.group(1)
            out.append("")
            continue
        if line.startswith("    ") and (not out or out[-1].strip() == "" or out[-1].startswith("    ")):
            out.append("")  # an indented code block
            continue
        out.append(re.sub(r"(`+)(?:(?!\1).)+?\1", "", line) if spans else line)
    return "\n".join(out)


def slug(heading):
    """GitHub's anchor for a heading's text."""
    h = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links: their text
    h = h.replace("`", "").strip().lower()
    h = re.sub(r"[^\w\- ]", "", h)
    return h.replace(" ", "-")


def anchors(path, cache={}):
    if path not in cache:
        seen, found = {}, set()
        for line in strip_code(open(path, encoding="utf-8").read(), spans=False).split("\n"):
            m = HEADING.match(line)
            if not m:
                continue
            s = slug(m.group(2))
            n = seen.get(s, 0)
            seen[s] = n + 1
            found.add(s if n == 0 else f"{s}-{n}")
        cache[path] = found
    return cache[path]


def pages(root):
    yield os.path.join(root, "README.md")
    for d, _, files in os.walk(os.path.join(root, "docs")):
        for f in sorted(files):
            if f.endswith(".md"):
                yield os.path.join(d, f)


def check_page(root, page):
    broken = []
    text = strip_code(open(page, encoding="utf-8").read())
    for lineno, line in enumerate(text.split("\n"), 1):
        for target in LINK.findall(line) + IMG.findall(line):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("//"):
                continue  # a URL (http:, https:, mailto:)
            path, _, anchor = target.partition("#")
            dest = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
            where = f"{os.path.relpath(page, root)}:{lineno}: ({target})"
            if not os.path.exists(dest):
                broken.append(f"{where} no such file {os.path.relpath(dest, root)}")
            elif not os.path.abspath(dest).startswith(os.path.abspath(root) + os.sep):
                broken.append(f"{where} points outside the repository")
            elif anchor and dest.endswith(".md") and anchor not in anchors(dest):
                broken.append(f"{where} no heading #{anchor} in {os.path.relpath(dest, root)}")
    return broken


def main():
    # GitHub's anchors for headings of this repository, checked by hand on github.com's rules.
    for heading, want in [("Containers: `container/` (podman, tested for real)",
                           "containers-container-podman-tested-for-real"),
                          ("3. Reading the results", "3-reading-the-results"),
                          ("`cefc keys robot`", "cefc-keys-robot"),
                          ("The network (Assumption 1)", "the-network-assumption-1")]:
        assert slug(heading) == want, (heading, slug(heading), want)
    root = os.path.abspath(sys.argv[1])
    broken, count = [], 0
    for page in pages(root):
        count += 1
        broken += check_page(root, page)
    readme = open(os.path.join(root, "README.md"), encoding="utf-8").read().split("\n")
    lines = len(readme) - (1 if readme and readme[-1] == "" else 0)
    if lines > 250:
        broken.append(f"README.md has {lines} lines (at most 250)")
    head = "\n".join(readme[:40])
    for cmd in ("make demo", "make test"):
        if cmd not in head:
            broken.append(f"README.md: `{cmd}` is not in the first 40 lines")
    for b in broken:
        print("FAIL " + b, file=sys.stderr)
    print(f"docs.links: {count} pages, README.md {lines} lines, {len(broken)} problem(s)")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
