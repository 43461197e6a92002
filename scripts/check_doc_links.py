#!/usr/bin/env python3
"""Check the documentation's links and the pointers to it.

1. Every relative link in README.md and docs/**/*.md, [text](path#anchor),
   must name an existing file, and its anchor a heading of that file
   (GitHub's heading anchors).
2. Every mention of a docs/ page in the repository's tracked text files
   (source comments, scripts, scenes, validation notes), `docs/NAME.md`,
   must name an existing page; where the mention is followed by quoted
   section names (`docs/performance.md, "Threads", "The waiting policy"`),
   each must be a heading of that page (or the part of one before ": ").

Usage, from anywhere in the repository:
    python3 scripts/check_doc_links.py
Prints one line per broken link or pointer (file:line: what) and exits 1
if there is any, 0 otherwise. Plain python3, no dependencies.
"""
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def headings(path):
    """Heading texts and GitHub anchors of a Markdown file."""
    texts, anchors, seen = set(), set(), {}
    fence = False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.lstrip().startswith("```"):
                fence = not fence
                continue
            m = None if fence else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
            if not m:
                continue
            text = m.group(1)
            texts.add(text.replace("`", ""))
            slug = re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            anchors.add(slug if n == 0 else f"{slug}-{n}")
    return texts, anchors


_cache = {}


def heading_info(path):
    if path not in _cache:
        _cache[path] = headings(path)
    return _cache[path]


def markdown_files():
    out = [os.path.join(ROOT, "README.md")]
    for d, _, files in os.walk(os.path.join(ROOT, "docs")):
        out += [os.path.join(d, f) for f in sorted(files) if f.endswith(".md")]
    return out


def check_links(errors):
    for md in markdown_files():
        rel = os.path.relpath(md, ROOT)
        fence = False
        with open(md, encoding="utf-8") as f:
            lines = f.readlines()
        for no, line in enumerate(lines, 1):
            if line.lstrip().startswith("```"):
                fence = not fence
                continue
            if fence:
                continue
            line = re.sub(r"`[^`]*`", "", line)
            for target in re.findall(r"\]\(([^)\s]+)\)", line):
                if re.match(r"[a-z]+:", target):
                    continue  # http:, https:, mailto:
                path, _, anchor = target.partition("#")
                dest = md if not path else os.path.normpath(os.path.join(os.path.dirname(md), path))
                if not os.path.exists(dest):
                    errors.append(f"{rel}:{no}: link to {target}: no such file")
                elif anchor and dest.endswith(".md") and anchor not in heading_info(dest)[1]:
                    errors.append(f"{rel}:{no}: link to {target}: no heading with anchor #{anchor}")


def tracked_files():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    return [f for f in out.stdout.splitlines() if os.path.isfile(os.path.join(ROOT, f))]


# docs/NAME.md, then optionally quoted section names: `docs/x.md "A"`,
# `docs/x.md, "A", "B"`, `docs/x.md ("A")`, `docs/x.md, section "A"`.
NAME = r'"[^"{};=<>]{1,80}"'
POINTER = re.compile(r'(?<![\w/.])docs/([\w/.-]+?\.md)'
                     r'((?:,\s*|\s*\(\s*|\s+)(?:section\s+)?' + NAME +
                     r'(?:\s*(?:,|and)\s*' + NAME + r')*)?')


def check_pointers(errors):
    for rel in tracked_files():
        if rel == "scripts/check_doc_links.py":
            continue  # its own examples
        try:
            with open(os.path.join(ROOT, rel), encoding="utf-8") as f:
                lines = f.readlines()
        except (UnicodeDecodeError, OSError):
            continue
        # Comment markers and line breaks out, so that a pointer and its
        # quoted section names may run over several comment lines; each
        # character remembers its line.
        text, line_of = [], []
        for no, line in enumerate(lines, 1):
            stripped = re.sub(r"^\s*(///?|#+|\*|--)?\s?", "", line.rstrip("\n")) + " "
            text.append(stripped)
            line_of += [no] * len(stripped)
        joined = "".join(text)
        for m in POINTER.finditer(joined):
            page = os.path.join(ROOT, "docs", m.group(1))
            no = line_of[m.start()]
            if not os.path.exists(page):
                errors.append(f"{rel}:{no}: docs/{m.group(1)}: no such page")
                continue
            names = re.findall(r'"([^"]+)"', m.group(2) or "")
            texts = heading_info(page)[0]
            # A heading "A: more" may be named by "A".
            texts = texts | {t.split(": ")[0] for t in texts}
            for name in names:
                name = re.sub(r"\s+", " ", name)
                if name not in texts:
                    errors.append(f'{rel}:{no}: docs/{m.group(1)}, "{name}": no such section')


def main():
    errors = []
    check_links(errors)
    check_pointers(errors)
    for e in errors:
        print(e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
