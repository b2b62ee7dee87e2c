"""A report with its writers: :class:`Report` is the content of :mod:`uuvkit.report.content`
plus :meth:`Report.write_html` and :meth:`Report.write_markdown`.

The renderers (:mod:`uuvkit.report.html`, :mod:`uuvkit.report.markdown`) read the content's
types and this module calls them, so the three form a chain, not a ring. The content's types
are re-exported here (``from uuvkit.report.document import Verdict`` reads as before).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from uuvkit.io import atomic_write_text
from uuvkit.report.content import (
    Alternative,
    Choice,
    Claim,
    Figure,
    Provenance,
    ReportContent,
    Verdict,
    View,
)
from uuvkit.report.html import render_html
from uuvkit.report.markdown import write_markdown

__all__ = ["Alternative", "Choice", "Claim", "Figure", "Provenance", "Report", "Verdict", "View"]


@dataclass
class Report(ReportContent):
    """A report under construction (see :mod:`uuvkit.report.content` for a tour), and its
    writers."""

    def write_html(self, path: str | os.PathLike[str]) -> Path:
        """Write the report as one self-contained HTML file (atomic); returns the path."""
        return atomic_write_text(path, render_html(self))

    def write_markdown(self, path: str | os.PathLike[str]) -> Path:
        """Write the report as Markdown (atomic); figures not from a file go to ``figures/``."""
        return write_markdown(self, path)
