"""The top-level static/ folder: the style sheets the explorer's panel HTML and the gallery page use
are read from there (one copy), not written into the code."""
from pathlib import Path

import numpy as np

from aeset.app import assets

ROOT = Path(__file__).resolve().parents[1]


def test_static_folder_is_the_one_assets_reads():
    assert assets.STATIC_DIR == ROOT / "static"
    for name in ("explorer", "gallery"):
        css = assets.stylesheet(name)
        assert "/*" not in css and "*/" not in css      # comments dropped
        assert css.count("{") == css.count("}") >= 3    # rules survive


def test_panel_tables_carry_the_static_stylesheet(ab_section_30x24):
    from aeset.app.figures import point_html

    sec = ab_section_30x24
    idx = tuple(int(i) for i in np.argwhere(sec.attainable)[0])
    text = point_html(sec, idx)
    assert text.startswith(assets.style_tag("explorer"))
    assert "border-collapse: collapse" in text         # as written in static/explorer.css


def test_no_inline_copy_of_the_panel_css_is_left_in_the_app():
    for py in (ROOT / "app").glob("*.py"):
        assert "border-collapse" not in py.read_text(), py.name
