"""The repository's documentation stands alone.

- No tracked file cites notes that live outside the repository (the old paper digest's section
  numbers, the old design notes, paths into a sibling folder).
- Every `docs/model.md §N` reference, anywhere, names a section docs/model.md has; so does every
  bare §N inside docs/model.md.
- Every relative link in README.md and docs/*.md points at a file of the repository (and, for a
  link into a Markdown page with `#anchor`, at one of its headings).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHECKED = ("neurocb/", "docs/", "configs/", "experiments/", "tests/", "scripts/", "benchmarks/", "README.md")

# Spelt in pieces so that this file does not contain what it looks for.
FORBIDDEN = ("SPEC" + " §", "DESIGN" + ".md", ".." + "/shared")

MODEL = ROOT / "docs" / "model.md"
SECTION_HEADING = re.compile(r"^## §(\d+) ", re.MULTILINE)
# `docs/model.md §2`, `docs/model.md §2–§5`, `docs/model.md §1, §10`, `docs/model.md §5: …`
MODEL_REF = re.compile(r"docs/model\.md((?:(?:\s*[,;]\s*|\s+and\s+|\s+)§\d+(?:\s*[–-]\s*§\d+)?)+)")
SECTION_SPAN = re.compile(r"§(\d+)(?:\s*[–-]\s*§(\d+))?")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^```.*?^```", re.MULTILINE | re.DOTALL)


def _tracked_files() -> list[Path]:
    """The checked files: git's tracked ones where this is a checkout, else every file there."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--", *CHECKED], cwd=ROOT, capture_output=True,
                             check=True, timeout=60).stdout
        names = [n for n in out.decode().split("\0") if n]
    except (OSError, subprocess.SubprocessError):
        names = []
    if names:
        return [ROOT / n for n in names if (ROOT / n).is_file()]
    files = [ROOT / "README.md"]
    for top in CHECKED[:-1]:
        files += [p for p in (ROOT / top).rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    return [p for p in files if p.is_file()]


def _text(path: Path) -> str | None:
    try:
        return path.read_text(encoding="utf-8")
    except (UnicodeDecodeError, OSError):
        return None  # binary (images) or unreadable: nothing to cite


def _sections() -> set[int]:
    return {int(n) for n in SECTION_HEADING.findall(MODEL.read_text(encoding="utf-8"))}


def _spans(text: str) -> list[int]:
    """Section numbers a reference names, ranges expanded (§2–§5 → 2, 3, 4, 5)."""
    out = []
    for lo, hi in SECTION_SPAN.findall(text):
        a, b = int(lo), int(hi or lo)
        out += list(range(min(a, b), max(a, b) + 1))
    return out


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    seen: dict[str, int] = {}
    anchors = set()
    for heading in re.findall(r"^#{1,6}\s+(.*?)\s*#*\s*$", text, re.MULTILINE):
        slug = _slug(heading)
        k = seen.get(slug, 0)
        seen[slug] = k + 1
        anchors.add(slug if k == 0 else f"{slug}-{k}")
    return anchors


def test_model_has_the_numbered_sections():
    sections = _sections()
    assert set(range(1, 11)) <= sections, f"docs/model.md lacks sections {sorted(set(range(1, 11)) - sections)}"


def test_no_file_cites_notes_outside_the_repository():
    found = []
    for path in _tracked_files():
        text = _text(path)
        if text is None:
            continue
        for word in FORBIDDEN:
            for m in re.finditer(re.escape(word), text):
                found.append(f"{path.relative_to(ROOT)}:{_line(text, m.start())}: {word!r}")
    assert not found, "references that do not resolve inside the repository:\n" + "\n".join(found)


def test_every_model_reference_names_a_section():
    sections = _sections()
    bad = []
    for path in _tracked_files():
        text = _text(path)
        if text is None:
            continue
        for m in MODEL_REF.finditer(text):
            missing = [n for n in _spans(m.group(1)) if n not in sections]
            if missing:
                bad.append(f"{path.relative_to(ROOT)}:{_line(text, m.start())}: {m.group(0)!r} (no §{missing})")
    model = MODEL.read_text(encoding="utf-8")
    for m in SECTION_SPAN.finditer(model):
        missing = [n for n in _spans(m.group(0)) if n not in sections]
        if missing:
            bad.append(f"docs/model.md:{_line(model, m.start())}: {m.group(0)!r} (no §{missing})")
    assert not bad, "references to sections docs/model.md does not have:\n" + "\n".join(bad)


def test_model_references_are_found():
    """The reference pattern itself: what it must and must not read as a section reference."""
    assert _spans(MODEL_REF.search("(docs/model.md §2–§5)").group(1)) == [2, 3, 4, 5]
    assert _spans(MODEL_REF.search("(docs/model.md §1, §10)").group(1)) == [1, 10]
    assert _spans(MODEL_REF.search("docs/model.md §5: 1").group(1)) == [5]
    assert MODEL_REF.search("cite it as `docs/model.md §N`") is None


def _pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


@pytest.mark.parametrize("page", _pages(), ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page: Path):
    text = FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), page.read_text(encoding="utf-8"))
    bad = []
    for m in LINK.finditer(text):
        target = m.group(1)
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.IGNORECASE):
            continue  # http:, https:, mailto:
        where = f"{page.relative_to(ROOT)}:{_line(text, m.start())}: {target}"
        path_part, _, anchor = target.partition("#")
        if path_part.startswith("/"):
            bad.append(f"{where} (an absolute path, not a link inside the repository)")
            continue
        dest = (page.parent / path_part).resolve() if path_part else page.resolve()
        if ROOT not in dest.parents and dest != ROOT:
            bad.append(f"{where} (outside the repository)")
        elif not dest.exists():
            bad.append(f"{where} (no such file)")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            bad.append(f"{where} (no heading #{anchor} in {dest.relative_to(ROOT)})")
    assert not bad, "broken links:\n" + "\n".join(bad)


def _quick_start_lines() -> list[str]:
    """The commands of the README's Quick start: the lines of its one ```bash block."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("\n## Quick start\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"^```bash\n(.*?)^```", section, re.MULTILINE | re.DOTALL)
    assert len(blocks) == 1, "the Quick start has one ```bash block"
    return [line.strip() for line in blocks[0].splitlines() if line.strip()]


def test_ci_runs_the_readme_quick_start_exactly():
    """`.ci/run`'s commands after its set-up are the README's Quick-start lines, in order, so
    the two cannot drift apart; neither activates a virtual environment."""
    lines = _quick_start_lines()
    assert len(lines) == 2 and lines[0].startswith("bash scripts/install.sh")
    script = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    commands = [line.strip() for line in script if line.strip() and not line.lstrip().startswith("#")]
    assert commands[-len(lines):] == lines, commands
    assert not any("activate" in c for c in commands + lines)


def test_the_quick_start_uses_the_venv_install_sh_makes():
    """The Quick start calls the programs of the `.venv/` that scripts/install.sh creates (and
    that .gitignore keeps out of git), never a bare `python`, which stock Debian does not have."""
    install = (ROOT / "scripts" / "install.sh").read_text(encoding="utf-8")
    assert 'venv="${NEUROCB_VENV:-.venv}"' in install, "install.sh's default environment is .venv/"
    assert '-m venv --clear "$venv"' in install and 'py="$venv/bin/python"' in install
    assert ".venv/" in (ROOT / ".gitignore").read_text().splitlines()
    for line in _quick_start_lines():
        for word in re.split(r"\s*&&\s*|\s+", line):
            assert word not in ("python", "python3", "neurocb", "pip"), line
