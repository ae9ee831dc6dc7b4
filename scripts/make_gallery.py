"""Screenshots of the explorer for every paper preset, and an index.html showing them.

    python scripts/make_gallery.py                       # build/gallery/<preset>.png + index.html
    python scripts/make_gallery.py --out docs/gallery --only f16-fig6b,f18-fig4b,f14-fig9

One explorer server and one headless chromium tab for all presets (``aeset.app.studio.Studio``):
each preset is chosen in the tab through the session, the scene is waited for by its pixels
(markers drawn, two identical screenshots in a row), then the page is saved.  Sections show
the legend and stability map in the panel; line presets show the line's figures.
Exits 1 (naming the preset) if any screenshot fails, so CI cannot pass on a broken gallery.
"""
from __future__ import annotations

import argparse
import html
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    from aeset.app.studio import ShotError, Studio, parse_size
    from aeset.engine.presets import PRESETS

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "build" / "gallery")
    ap.add_argument("--only", help="comma-separated preset names (default: all)")
    ap.add_argument("--size", default="1280x800")
    ap.add_argument("--cache", type=Path, help="section cache folder")
    ap.add_argument("--no-index", action="store_true", help="PNGs only (for docs/gallery)")
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.only.split(",")] if args.only else list(PRESETS)
    unknown = [n for n in names if n not in PRESETS]
    if unknown:
        print(f"make_gallery: unknown preset(s) {', '.join(unknown)}", file=sys.stderr)
        return 2
    size = parse_size(args.size)
    args.out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    done, failed = [], []
    try:
        with Studio(size=size, cache_dir=args.cache) as studio:
            tab = studio.open_tab()
            tab.wait_rendered(60)
            for name in names:
                t0 = time.perf_counter()
                p = PRESETS[name]
                try:
                    tab.layout(tab.frame_preset(name))
                    path = tab.screenshot(args.out / f"{name}.png", 60)
                except ShotError as e:
                    failed.append((name, str(e)))
                    print(f"{name}: FAILED: {e}", file=sys.stderr, flush=True)
                    continue
                dt = time.perf_counter() - t0
                done.append((name, p, path, dt))
                print(f"{name:<10} {dt:5.1f} s  {path}", flush=True)
    except ShotError as e:
        print(f"make_gallery: {e}", file=sys.stderr)
        return 1
    if not args.no_index:
        write_index(args.out / "index.html", done, failed)
    total = time.perf_counter() - t_all
    print(f"gallery: {len(done)} screenshot(s) in {total:.1f} s -> {args.out}"
          + ("" if args.no_index else f" (index {args.out / 'index.html'})"))
    if failed:
        print(f"make_gallery: {len(failed)} preset(s) failed: {', '.join(n for n, _ in failed)}", file=sys.stderr)
        return 1
    return 0


def write_index(path: Path, done, failed) -> None:
    from aeset.app.form import host_section

    cards = []
    for name, p, png, dt in done:
        title = p.spec.title or p.description
        host = host_section(name) if p.kind == "line" else None
        kind = (f"line: its figures in the panel; the scene shows {host}, whose plane holds it" if host else
                "line: its figures in the panel") if p.kind == "line" else "section"
        cards.append(f"<figure id='{html.escape(name)}'><a href='{html.escape(png.name)}'>"
                     f"<img src='{html.escape(png.name)}' alt='{html.escape(title)}' loading='lazy'></a>"
                     f"<figcaption><b>{html.escape(name)}</b> — {html.escape(p.figure)}: {html.escape(title)}"
                     f"<br><small>{html.escape(p.description)}; {kind}; {dt:.1f} s</small></figcaption></figure>")
    bad = "".join(f"<li>{html.escape(n)}: {html.escape(e)}</li>" for n, e in failed)
    from aeset.app.assets import style_tag

    path.write_text(f"""<!doctype html>
<html><head><meta charset="utf-8"><title>aeset explorer gallery</title>
{style_tag("gallery")}</head>
<body><h1>aeset explorer: the paper's presets</h1>
<p>Screenshots made headlessly by <code>scripts/make_gallery.py</code> (system chromium, one explorer
server for all); {len(done)} preset(s), made {time.strftime('%Y-%m-%d %H:%M')}.</p>
{'<h2>Failed</h2><ul>' + bad + '</ul>' if bad else ''}
{''.join(cards)}
</body></html>
""")


if __name__ == "__main__":
    sys.exit(main())
