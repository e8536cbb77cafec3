"""The README is the front door: short, runnable as written, and its links lead somewhere."""

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text(encoding="utf-8")


def test_readme_is_short() -> None:
    assert len(README.splitlines()) <= 250


def test_the_two_commands_stand_as_they_are() -> None:
    assert (
        'python3 -m venv .venv && .venv/bin/pip install ".[render]" && .venv/bin/corca render '
        "--scenario crossing --policy corca --out runs/crossing.mp4" in README
    )
    assert "python3 -m venv .venv && . .venv/bin/activate && bash scripts/check.sh" in README


def test_shell_examples_call_corca_from_the_venv() -> None:
    blocks = re.findall(r"```bash\n(.*?)```", README, flags=re.S)
    assert blocks
    for block in blocks:
        for line in block.splitlines():
            assert not re.match(r"\s*corca ", line), f"bare corca is not on PATH: {line}"


def test_relative_links_exist_and_no_private_folders_are_named() -> None:
    for page in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        text = page.read_text(encoding="utf-8")
        assert "shared/" not in text, page
        for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text):
            if "://" not in target:
                assert (page.parent / target).exists(), f"{page.name}: {target}"
