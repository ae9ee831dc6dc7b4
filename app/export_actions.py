"""The export actions of a tab: the shown section, line, curves or a figure as a file download.

``Exporting`` is the part of ``Session`` that turns what the chain shows into bytes
(``exports``) and sends them to the tab; a figure is exported only while its identity is the
chain's (``Chain.figure``), so it can never go out against another selection.
"""
from __future__ import annotations

from aeset.engine.errors import SpecError

from . import exports
from .panel import guarded


class Exporting:
    @guarded
    def export_h5(self) -> str:
        sec = self.section
        if sec is None:
            raise SpecError("no section to export")
        name = f"{sec.attrs.get('aircraft', 'section')}-{'x'.join(a.name for a in sec.axes)}.h5"
        return self._download(name, exports.h5_bytes(sec))

    @guarded
    def export_curves(self) -> str:
        """The shown section's boundary curves as CSV (one row a vertex)."""
        sec = self.section
        if sec is None:
            raise SpecError("no section to export")
        return self._download(f"curves-{self.chain.identity('section').stem()}.csv", exports.curves_csv(sec))

    @guarded
    def export_line(self, fmt: str) -> str:
        """The shown line's data as HDF5 (a 1-axis section file) or CSV (one row a point)."""
        line = self.line
        if line is None:
            raise SpecError("no line yet: click a point and draw a line through it")
        stem = f"line-{self.chain.identity('line').stem()}"
        if fmt == "h5":
            return self._download(f"{stem}.h5", exports.h5_bytes(line))
        if fmt == "csv":
            return self._download(f"{stem}.csv", exports.line_csv(line))
        raise SpecError(f"unknown line format {fmt!r}; use h5 or csv")

    @guarded
    def export_figure(self, which: str, fmt: str) -> str:
        got = self.chain.figure(which)
        if got is None:
            raise SpecError(f"no {which} figure for what is shown now")
        ident, fig = got
        stem = which.replace("line: ", "line-").replace(" ", "-")
        data = exports.figure_bytes(fig, fmt)
        return self._download(f"{stem}_{ident.stem()}.{fmt}", data)

    def _download(self, name: str, data: bytes) -> str:
        self.client.send_file_download(name, data, save_immediately=True)
        self.last_download = (name, len(data))
        self.last_download_data = data  # what was sent (tests read it back)
        return self.say(f"sent {name} ({len(data) / 1024:.0f} kB)")


__all__ = ["Exporting"]
