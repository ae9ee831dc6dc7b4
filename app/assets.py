"""The files in the top-level `static/` folder: style sheets the explorer's panel HTML and the
screenshot gallery page inline. They sit next to the source, as `data/` does (README, layout)."""
from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

STATIC_DIR = Path(__file__).resolve().parent.parent / "static"


@lru_cache(maxsize=None)
def stylesheet(name: str) -> str:
    """The text of `static/<name>.css`, comments and blank lines dropped."""
    text = re.sub(r"/\*.*?\*/", "", (STATIC_DIR / f"{name}.css").read_text(encoding="utf-8"), flags=re.S)
    return " ".join(line.strip() for line in text.splitlines() if line.strip())


def style_tag(name: str) -> str:
    """`<style>` element holding `static/<name>.css`, to put in front of a panel's HTML."""
    return f"<style>{stylesheet(name)}</style>"
