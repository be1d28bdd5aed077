#!/usr/bin/env python3
"""Every path the project's text cites exists.

Checks, from the repository root given as the only argument:
  - every relative Markdown link ([text](target)) in README.md, docs/ and the other *.md files;
  - every repository path cited (app/…, dsl/…, engine/…, device/…, sessions/…, tests/…, models/…,
    examples/…, docs/…, bench/…, scripts/…, .ci/…) in the Markdown, in models/ and in the
    comments of the sources (C++, CMake, shell, Python);
  - every upper-case document name (e.g. ARCHITECTURE.md) cited anywhere in those.
A glob (models/bodies/*.toml) must match at least one file. Prints each broken citation as
path:line:col: error: … and exits 1 if there is any.
"""
import glob
import os
import re
import sys

TOP = ("app", "dsl", "engine", "device", "sessions", "tests", "models", "examples", "docs",
       "bench", "scripts", ".ci")
# A repository path: a top-level folder, then path characters; not the tail of a longer path
# ("/tmp/x/docs/a.md", "$ROOT/models") nor a word ("sub-models/").
CITED = re.compile(r"(?<![\w./$-])(?:%s)/[\w./*-]*" % "|".join(re.escape(t) for t in TOP))
DOC_NAME = re.compile(r"(?<![\w/.-])[A-Z][A-Z0-9_-]+\.md\b")
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
# The paper's documents live beside the repository, not in it (see README.md).
EXTERNAL_DOCS = {"ERRATA.md"}
# Placeholders in usage text, not paths: tests/dsl/golden/NAME.dorsa, PATIENT/DATE-TIME-SCRIPT.
PLACEHOLDER = re.compile(r"(^|/)[A-Z][A-Z_-]*[A-Z](\.|/|$)|\.\.\.|…")

SOURCE_SUFFIXES = (".hpp", ".cpp", ".h", ".cc")
HASH_COMMENT_SUFFIXES = (".sh", ".py", ".toml", ".cmake", ".dict")


def comment_lines(path, text):
    """(line number, line) with everything but comments blanked, so that columns stay those of
    the file: the comments of source files; whole lines of Markdown and XML (prose)."""
    lines = text.split("\n")
    name = os.path.basename(path)
    if path.endswith(SOURCE_SUFFIXES):
        in_block = False
        for i, line in enumerate(lines, 1):
            keep = [False] * len(line)
            j = 0
            while j < len(line):
                if in_block:
                    end = line.find("*/", j)
                    stop = len(line) if end < 0 else end
                    for k in range(j, stop):
                        keep[k] = True
                    if end < 0:
                        break
                    in_block, j = False, end + 2
                    continue
                line_c, block_c = line.find("//", j), line.find("/*", j)
                if line_c < 0 and block_c < 0:
                    break
                if block_c < 0 or (0 <= line_c < block_c):
                    for k in range(line_c + 2, len(line)):
                        keep[k] = True
                    break
                in_block, j = True, block_c + 2
            if any(keep):
                yield i, "".join(c if kept else " " for c, kept in zip(line, keep))
    elif path.endswith(HASH_COMMENT_SUFFIXES) or name in ("CMakeLists.txt", "run"):
        for i, line in enumerate(lines, 1):
            k = line.find("#")
            if k >= 0:
                yield i, " " * (k + 1) + line[k + 1:]
    else:  # Markdown, XML models: all prose
        yield from enumerate(lines, 1)


def exists(root, rel):
    rel = rel.rstrip(".,;:")
    if "*" in rel:
        return bool(glob.glob(os.path.join(root, rel)))
    path = os.path.join(root, rel)
    # "engine/plant/sensor_chain" names a component: its header or source.
    return any(os.path.exists(path + ext) for ext in ("", ".hpp", ".cpp"))


def files(root):
    for top in TOP + ("",):
        base = os.path.join(root, top)
        if top == "":
            for f in os.listdir(root):
                if os.path.isfile(os.path.join(root, f)) and (f.endswith(".md") or f == "CMakeLists.txt"):
                    yield f
            continue
        for dirpath, dirnames, filenames in os.walk(base):
            # Golden inputs and outputs are data written to be wrong; they cite nothing.
            dirnames[:] = [d for d in dirnames if d not in ("golden", "__pycache__")]
            for f in filenames:
                rel = os.path.relpath(os.path.join(dirpath, f), root)
                if f.endswith(SOURCE_SUFFIXES + HASH_COMMENT_SUFFIXES + (".md", ".xml")) or \
                        f in ("CMakeLists.txt", "run"):
                    yield rel


def self_test():
    """The checker finds what it must: a tree with one broken citation of each kind, and one
    good one of each, gives exactly the broken ones."""
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        def write(rel, text):
            os.makedirs(os.path.join(root, os.path.dirname(rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w", encoding="utf-8") as f:
                f.write(text)
        write("README.md", "[ok](docs/a.md) [broken](docs/missing.md) [web](https://x.org/y.md)\n")
        write("docs/a.md", "See engine/x.hpp and engine/gone.hpp, [up](../README.md#top).\n")
        write("engine/x.hpp", '// engine/x and models/*.toml and GONE-NOTES.md\n'
                              'const char* s = "engine/not-a-comment.hpp";  /* docs/nope.md */\n')
        write("models/m.toml", "# docs/a.md, docs/safety.md\nkey = 'engine/in-a-value.hpp'\n")
        out = subprocess.run([sys.executable, __file__, root], capture_output=True, text=True)
        found = sorted(line.split(": error: ")[0] for line in out.stdout.splitlines()
                       if ": error: " in line)
        expected = ["README.md:1:26", "docs/a.md:1:22", "engine/x.hpp:1:35", "engine/x.hpp:2:49",
                    "models/m.toml:1:14"]
        if out.returncode != 1 or found != expected:
            print(f"cited_paths self-test: expected {expected}, exit 1; got {found}, exit "
                  f"{out.returncode}\n{out.stdout}")
            return 1
    print("cited_paths self-test: finds every kind of broken citation and only those")
    return 0


def main():
    if sys.argv[1:2] == ["--self-test"]:
        return self_test()
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    all_docs = {f for _, _, fs in os.walk(root) for f in fs if f.endswith(".md")}
    broken = []
    checked = 0
    me = os.path.relpath(os.path.abspath(__file__), root)
    for rel in sorted(set(files(root)) - {me}):  # its self-test's inputs are broken on purpose
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            text = f.read()
        is_md = rel.endswith(".md")
        for n, line in comment_lines(rel, text):
            links = []  # the spans of link targets, checked once as links
            if is_md:
                for m in LINK.finditer(line):
                    links.append(m.span(1))
                    target = m.group(1).split("#")[0]
                    if not target or re.match(r"^[a-z]+:", target):
                        continue
                    checked += 1
                    resolved = os.path.normpath(os.path.join(os.path.dirname(rel), target))
                    if not exists(root, resolved):
                        broken.append((rel, n, m.start(1) + 1, f"link to '{target}': no such file"))
            for m in CITED.finditer(line):
                cited = m.group(0).rstrip(".,;:")
                if PLACEHOLDER.search(cited) or any(a <= m.start() < b for a, b in links):
                    continue
                checked += 1
                if not exists(root, cited):
                    broken.append((rel, n, m.start() + 1, f"cites '{cited}': no such file or folder"))
            for m in DOC_NAME.finditer(line):
                if m.group(0) in EXTERNAL_DOCS:
                    continue
                checked += 1
                if m.group(0) not in all_docs:
                    broken.append((rel, n, m.start() + 1,
                                   f"cites '{m.group(0)}': no such document in the repository"))
    for rel, n, col, msg in broken:
        print(f"{rel}:{n}:{col}: error: {msg}")
    print(f"cited_paths: {checked} citations checked, {len(broken)} broken")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
