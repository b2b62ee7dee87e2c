"""Static figures made smaller for a page: a PNG drawn by matplotlib (anti-aliased lines on
flat colours) is re-encoded with a palette of 256 colours, which a reader cannot tell from the
original and which is about a third of its size (``docs/report.md``). The figure's file on
disk is left as it was drawn; only the copy inside the page is re-encoded."""

from __future__ import annotations

import io

#: Colours of the palette a page's PNG copies are reduced to.
PALETTE_COLOURS = 256
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def compact_png(data: bytes) -> bytes:
    """``data`` (a PNG) re-encoded with a 256-colour palette, or ``data`` itself when that is
    not smaller, is not a PNG, or Pillow (matplotlib's own dependency) is not installed."""
    if not data.startswith(_PNG_SIGNATURE):
        return data
    try:
        from PIL import Image
    except ImportError:  # a report without matplotlib's figures may lack Pillow
        return data
    try:
        with Image.open(io.BytesIO(data)) as image:
            lowest = (image.getchannel("A").getextrema()[0]
                      if image.mode in ("RGBA", "LA") else 255)
            alpha = isinstance(lowest, int | float) and lowest < 255
            if alpha:  # transparency would be lost: keep the original
                return data
            reduced = image.convert("RGB").quantize(colors=PALETTE_COLOURS,
                                                    method=Image.Quantize.MEDIANCUT)
            buffer = io.BytesIO()  # in memory: the page's copy, not a file
            reduced.save(buffer, format="PNG", optimize=True)
    except (OSError, ValueError):  # not a PNG Pillow can read: embed it as it came
        return data
    packed = buffer.getvalue()
    return packed if len(packed) < len(data) else data
