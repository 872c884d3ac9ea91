"""The Markdown files: every relative link resolves (the file, and the heading its #anchor
names), no machine-local path is written down, and the README stays a first screen."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
FENCE = re.compile(r"^(```|~~~)")
MACHINE_LOCAL = re.compile(r"(?<![\w.])/(?:work|tmp)/")


def markdown_files() -> list[Path]:
    """The committed Markdown files (git ls-files; every *.md outside .venv without git)."""
    try:
        names = subprocess.run(["git", "ls-files", "*.md"], cwd=ROOT, capture_output=True,
                               text=True, check=True).stdout.split()
        return [ROOT / name for name in names if (ROOT / name).is_file()]
    except (OSError, subprocess.CalledProcessError):
        return [p for p in ROOT.rglob("*.md") if ".venv" not in p.parts]


def prose(text: str) -> list[str]:
    """The lines outside fenced code blocks, with inline code removed."""
    lines, fenced = [], False
    for line in text.splitlines():
        if FENCE.match(line.lstrip()):
            fenced = not fenced
            continue
        if not fenced:
            lines.append(re.sub(r"`[^`]*`", "", line))
    return lines


def anchors(path: Path) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation but hyphens and underscores dropped,
    spaces as hyphens; a repeated heading gets -1, -2, ..."""
    seen: dict[str, int] = {}
    out = set()
    fenced = False
    for line in path.read_text().splitlines():
        if FENCE.match(line.lstrip()):
            fenced = not fenced
        match = None if fenced else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not match:
            continue
        text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", match.group(1))  # a link: its text
        slug = re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        out.add(slug if count == 0 else f"{slug}-{count}")
    return out


def links(path: Path) -> list[str]:
    return [target for line in prose(path.read_text()) for target in LINK.findall(line)]


def test_markdown_files_are_found():
    names = {p.relative_to(ROOT).as_posix() for p in markdown_files()}
    assert {"README.md", "workflows/README.md", "docs/campaign.md",
            "results/reference/README.md", "results/reference/CAMPAIGN.md"} <= names


@pytest.mark.parametrize("path", markdown_files(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(path):
    broken = []
    for target in links(path):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        file, _, anchor = unquote(target).partition("#")
        resolved = (path.parent / file).resolve() if file else path
        if not resolved.exists():
            broken.append(f"{target}: no {file}")
        elif anchor and resolved.suffix == ".md" and anchor not in anchors(resolved):
            broken.append(f"{target}: no heading #{anchor} in {file or path.name}")
    assert not broken, broken


@pytest.mark.parametrize("path", markdown_files(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_machine_local_path(path):
    found = [line for line in path.read_text().splitlines() if MACHINE_LOCAL.search(line)]
    assert not found, found


def test_the_anchor_rule_matches_githubs():
    page = ROOT / "results" / "reference" / "README.md"
    assert "the-reference-set-issue-17-2026-12-16-five-configurations-two-seeds-one-recipe" in \
        anchors(page)
    assert "why-the-reference-runs-train-on---task-steer-not---task-paper" in \
        anchors(ROOT / "docs" / "spec.md")


def test_the_readme_is_a_first_screen():
    """At most about 150 lines, and its three commands in order: setup and tests, the smoke
    pipeline, the full run (the default config)."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    commands = [text.index(c) for c in ("./setup.sh && .venv/bin/pytest",
                                        "--configfile workflows/config/smoke.yaml",
                                        ".venv/bin/snakemake --cores 2 figures\n")]
    assert commands == sorted(commands)
    assert "workflows/profiles/slurm" in text
