#!/usr/bin/env python3
"""Checks the Markdown links of the documentation, without the network.

Every link in README.md, CHANGELOG.md, docs/*.md and crates/*/README.md (or in the files given
on the command line) is checked:

- a relative link must name a file or directory that exists, relative to the file it is in;
- a `#anchor` (alone, or after a Markdown file) must match a heading of the target file, slugged
  as GitHub slugs headings (lowercase; punctuation and symbols dropped except `-` and `_`; each
  space becomes `-`; letters of any script kept; repeated headings get `-1`, `-2`, ...), or an
  explicit `<a id=...>` / `<a name=...>` anchor;
- http(s) links are not fetched: they are listed, with a count.

Links inside fenced code blocks and inline code spans are not links and are skipped. Exit status
1 lists every broken link as `file:line: target: reason`; 0 means every link resolves.

    python3 scripts/check-links.py               # the repository's docs
    python3 scripts/check-links.py FILE.md ...   # just these
    python3 scripts/check-links.py --self-test   # a negative control: a broken link is caught

Standard library only.
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
import unicodedata
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterable, Iterator, List, Optional, Set, Tuple
from urllib.parse import unquote

ROOT = Path(__file__).resolve().parent.parent

FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})")
ATX = re.compile(r"^ {0,3}(#{1,6})(?:[ \t]+(.*?))?(?:[ \t]+#+)?[ \t]*$")
SETEXT = re.compile(r"^ {0,3}(=+|-+)[ \t]*$")
REF_DEF = re.compile(r"^ {0,3}\[([^\]]+)\]:[ \t]*(<[^>]*>|\S+)")
AUTOLINK = re.compile(r"<((?:https?|mailto):[^<>\s]+)>")
HTML_ATTR = re.compile(r"""<(?:a|img)\b[^>]*?\b(href|src)\s*=\s*["']([^"']+)["']""", re.I)
HTML_ANCHOR = re.compile(r"""<a\b[^>]*?\b(?:id|name)\s*=\s*["']([^"']+)["']""", re.I)
HTML_TAG = re.compile(r"<[^>]+>")
HTML_COMMENT = re.compile(r"<!--.*?-->", re.S)
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
LINE_ANCHOR = re.compile(r"^L\d+(-L\d+)?$")


def default_files(root: Path) -> List[Path]:
    """README.md, CHANGELOG.md, docs/*.md and crates/*/README.md under `root`, those that exist."""
    files = [root / "README.md", root / "CHANGELOG.md"]
    files += sorted((root / "docs").glob("*.md"))
    files += sorted((root / "crates").glob("*/README.md"))
    return [f for f in files if f.is_file()]


# --- Headings and their slugs -------------------------------------------------------------


def _keep(ch: str) -> bool:
    """Whether GitHub's slugger keeps `ch`: letters, non-enclosing marks, decimal and letter
    numbers, connector punctuation (`_`), `-` and spaces; every other punctuation mark and
    symbol goes, and so do other numbers such as superscripts and subscripts (², ₁)."""
    if ch in "- ":
        return True
    cat = unicodedata.category(ch)
    return cat[0] == "L" or cat in ("Mn", "Mc", "Nd", "Nl", "Pc")


def heading_text(raw: str) -> str:
    """The text GitHub renders for a heading's Markdown: code spans, links and images by their
    text, emphasis markers and HTML tags dropped."""
    out = []
    pos = 0
    for m in CODE_SPAN.finditer(raw):
        out.append(_inline_text(raw[pos : m.start()]))
        out.append(m.group(2).strip())
        pos = m.end()
    out.append(_inline_text(raw[pos:]))
    return "".join(out).strip()


def _inline_text(s: str) -> str:
    s = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", s)  # links and images: their text
    s = re.sub(r"\[([^\]]*)\]\[[^\]]*\]", r"\1", s)  # reference links
    s = HTML_TAG.sub("", s)
    s = re.sub(r"\\(.)", r"\1", s)  # backslash escapes
    s = s.replace("*", "")
    s = re.sub(r"(?<![0-9A-Za-z])_+|_+(?![0-9A-Za-z])", "", s)  # _emphasis_, not snake_case
    return s


def slug(text: str) -> str:
    """GitHub's anchor for a heading whose rendered text is `text`."""
    return "".join(ch for ch in text.lower() if _keep(ch)).replace(" ", "-")


def _lines_outside_code(text: str) -> Iterator[Tuple[int, str, bool]]:
    """(line number, line, inside a fenced code block) for every line."""
    fence: Optional[str] = None
    for n, line in enumerate(text.split("\n"), 1):
        m = FENCE.match(line)
        if fence is None and m:
            fence = m.group(1)[0] * len(m.group(1))
            yield n, line, True
            continue
        if fence is not None:
            if line.strip().startswith(fence) and line.strip().strip(fence[0]) == "":
                fence = None
            yield n, line, True
            continue
        yield n, line, False


def anchors(text: str) -> Set[str]:
    """Every anchor a Markdown text defines: its headings' slugs (with GitHub's -1, -2 for
    repeats) and explicit HTML anchors."""
    seen: Dict[str, int] = {}
    found: Set[str] = set()

    def add(heading: str) -> None:
        base = slug(heading_text(heading))
        n = seen.get(base, 0)
        seen[base] = n + 1
        found.add(base if n == 0 else f"{base}-{n}")

    prev: Optional[str] = None
    for _, line, in_code in _lines_outside_code(HTML_COMMENT.sub("", text)):
        if in_code:
            prev = None
            continue
        m = ATX.match(line)
        if m:
            add(m.group(2) or "")
            prev = None
            continue
        if (
            SETEXT.match(line)
            and prev is not None
            and prev.strip()
            and not prev.lstrip().startswith(("|", "-", "*", "+", ">", "#"))
        ):
            add(prev.strip())
            prev = None
            continue
        for a in HTML_ANCHOR.findall(line):
            found.add(a)
        prev = line
    return found


# --- Links ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Link:
    file: Path
    line: int
    target: str


def _blank_code_spans(line: str) -> str:
    """The line with inline code spans blanked out (same length, so nothing inside them parses
    as a link)."""
    return CODE_SPAN.sub(lambda m: " " * len(m.group(0)), line)


def _destination(s: str, i: int) -> Optional[str]:
    """The link destination starting at s[i] (just after `](`), or None if there is none."""
    while i < len(s) and s[i] in " \t":
        i += 1
    if i < len(s) and s[i] == "<":
        j = s.find(">", i)
        return s[i + 1 : j] if j > i else None
    depth, j = 0, i
    while j < len(s):
        c = s[j]
        if c == "\\":
            j += 2
            continue
        if c.isspace():
            break
        if c == "(":
            depth += 1
        elif c == ")":
            if depth == 0:
                break
            depth -= 1
        j += 1
    return s[i:j] if j > i else None


def links(path: Path, text: str) -> List[Link]:
    """Every link in a Markdown text: inline links and images, reference definitions,
    autolinks and HTML href/src attributes, outside code."""
    out: List[Link] = []
    text = HTML_COMMENT.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    for n, line, in_code in _lines_outside_code(text):
        if in_code:
            continue
        line = _blank_code_spans(line)
        m = REF_DEF.match(line)
        if m:
            out.append(Link(path, n, m.group(2).strip("<>")))
            continue
        pos = 0
        while True:
            k = line.find("](", pos)
            if k < 0:
                break
            d = _destination(line, k + 2)
            if d is not None and "[" in line[:k]:
                out.append(Link(path, n, d))
            pos = k + 2
        for m in AUTOLINK.finditer(line):
            out.append(Link(path, n, m.group(1)))
        for _, target in HTML_ATTR.findall(line):
            out.append(Link(path, n, target))
    return out


# --- Checking -------------------------------------------------------------------------------


class Checker:
    def __init__(self) -> None:
        self._anchors: Dict[Path, Set[str]] = {}

    def anchors_of(self, path: Path) -> Set[str]:
        if path not in self._anchors:
            self._anchors[path] = anchors(path.read_text(encoding="utf-8"))
        return self._anchors[path]

    def check(self, link: Link) -> Optional[str]:
        """Why `link` is broken, or None if it resolves (or is external)."""
        t = link.target
        if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", t):
            return None  # http(s), mailto, ...: not fetched
        if t.startswith("//"):
            return None
        path_part, _, fragment = t.partition("#")
        path_part = unquote(path_part.split("?", 1)[0])
        if path_part:
            if path_part.startswith("/"):
                return "absolute path (use a path relative to the file)"
            target = (link.file.parent / path_part).resolve()
            if not target.exists():
                return "no such file or directory"
        else:
            target = link.file.resolve()
        if fragment:
            fragment = unquote(fragment)
            if target.is_dir():
                return f"anchor #{fragment} on a directory"
            if target.suffix.lower() in (".md", ".markdown"):
                if fragment not in self.anchors_of(target):
                    return f"no heading with anchor #{fragment} in {os.path.relpath(target, link.file.parent)}"
            elif not LINE_ANCHOR.match(fragment):
                return f"anchor #{fragment} into a file that is not Markdown"
        return None


def run(files: Iterable[Path]) -> Tuple[List[Tuple[Link, str]], List[Link]]:
    """Checks every link of `files`; returns (broken links with the reason, external links)."""
    checker = Checker()
    broken: List[Tuple[Link, str]] = []
    external: List[Link] = []
    for f in files:
        for link in links(f, f.read_text(encoding="utf-8")):
            if re.match(r"^https?://", link.target):
                external.append(link)
                continue
            why = checker.check(link)
            if why is not None:
                broken.append((link, why))
    return broken, external


def _rel(p: Path, base: Path) -> str:
    try:
        return str(p.relative_to(base))
    except ValueError:
        return str(p)


def report(files: List[Path], base: Path, out=sys.stdout) -> int:
    broken, external = run(files)
    total = sum(len(links(f, f.read_text(encoding="utf-8"))) for f in files)
    if external:
        print(f"external links (not fetched): {len(external)}", file=out)
        for link in external:
            print(f"  {_rel(link.file, base)}:{link.line}: {link.target}", file=out)
    for link, why in broken:
        print(f"{_rel(link.file, base)}:{link.line}: {link.target}: {why}", file=out)
    print(
        f"{len(files)} files, {total} links: {len(broken)} broken, {len(external)} external",
        file=out,
    )
    return 1 if broken else 0


# --- Self-test ------------------------------------------------------------------------------


def self_test() -> int:
    """A negative control: a temporary tree with good links and broken ones; the broken ones
    must be reported and the good ones must not."""
    cases = {
        "Fixed point: `I8F24`": "fixed-point-i8f24",
        "5. The paper's experiments as scenarios": "5-the-papers-experiments-as-scenarios",
        "### [Unreleased]": "unreleased",
        "Ψ and φ, l₁ (1/s²)": "ψ-and-φ-l-1s",
        "`u1_saturated` and _emphasis_": "u1_saturated-and-emphasis",
    }
    for raw, want in cases.items():
        got = slug(heading_text(raw.lstrip("# ")))
        assert got == want, f"slug({raw!r}) = {got!r}, want {want!r}"
    text = "# Top\n\n## Repeated\n\n## Repeated\n"
    assert anchors(text) == {"top", "repeated", "repeated-1"}, anchors(text)

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "docs").mkdir()
        (root / "docs" / "good.md").write_text(
            "# Good page\n\n## A section\n\n```sh\n[not a link](nowhere.md)\n```\n",
            encoding="utf-8",
        )
        (root / "README.md").write_text(
            "# Readme\n\n"
            "A [good link](docs/good.md), a [good anchor](docs/good.md#a-section),\n"
            "a [local anchor](#readme), `[code](nowhere.md)`, <https://example.org/x>,\n"
            "a [broken link](docs/missing.md) and a [broken anchor](docs/good.md#no-such).\n",
            encoding="utf-8",
        )
        files = default_files(root)
        assert len(files) == 2, files
        broken, external = run(files)
        targets = sorted(link.target for link, _ in broken)
        assert targets == ["docs/good.md#no-such", "docs/missing.md"], targets
        assert [link.target for link in external] == ["https://example.org/x"], external
        sink = open(os.devnull, "w")
        try:
            assert report(files, root, out=sink) == 1, "a broken link must fail the check"
            (root / "README.md").write_text("# Readme\n\n[good](docs/good.md#good-page)\n")
            assert report(default_files(root), root, out=sink) == 0, "good links must pass"
        finally:
            sink.close()
    print("self-test passed: the broken link and the broken anchor were reported, the good ones not")
    return 0


def main(argv: List[str]) -> int:
    if argv[:1] == ["--self-test"]:
        return self_test()
    if argv[:1] in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    files = [Path(a).resolve() for a in argv] if argv else default_files(ROOT)
    missing = [f for f in files if not f.is_file()]
    if missing:
        for f in missing:
            print(f"{f}: no such file", file=sys.stderr)
        return 2
    return report(files, ROOT)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
