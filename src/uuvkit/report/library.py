"""plotly.js as a page carries it: once, gzip-compressed and base64-encoded, unpacked by the
browser itself.

plotly.js is 4.8 MB of minified text; gzip -9 makes it 1.5 MB, base64 2.0 MB. The page holds
that text in a ``<script type="application/gzip">`` block and a small loader unpacks it with
the browser's own ``DecompressionStream`` (no network, nothing fetched) and runs it as an inline
script before the views are drawn. ``DecompressionStream`` is in Chromium 80+, Firefox 113+
and Safari 16.4+ (``docs/report.md``); an older browser is told so in place of each view, and
the page's self-check reports the error.
"""

from __future__ import annotations

import base64
import functools
import gzip

#: The ``id`` of the block holding the packed library.
LIBRARY_ID = "uuvkit-plotly"

#: Unpacks the library; ``window.__uuvkitLibrary`` is a promise settled once plotly has run
#: (rejected, with the reason, if it cannot be unpacked). Runs in the head, after the
#: page's error collector, so a failure is recorded.
LOADER = """
window.__uuvkitLibrary = (function () {
  var block = document.getElementById('LIBRARY_ID');
  if (!block) { return Promise.resolve(); }
  if (typeof DecompressionStream === 'undefined') {
    return Promise.reject(new Error('this browser cannot unpack the page\\'s plotting library: '
      + 'it needs DecompressionStream (Chromium 80+, Firefox 113+, Safari 16.4+)'));
  }
  try {
    var text = atob(block.textContent.trim()), bytes = new Uint8Array(text.length);
    for (var i = 0; i < text.length; i++) { bytes[i] = text.charCodeAt(i); }
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
  } catch (err) {
    return Promise.reject(err);
  }
  return new Response(stream).text().then(function (code) {
    var script = document.createElement('script');
    script.textContent = code;
    document.head.appendChild(script);  // runs now, synchronously, as an inline script
    if (typeof Plotly === 'undefined') { throw new Error('Plotly is not defined'); }
  });
})();
""".replace("LIBRARY_ID", LIBRARY_ID)


def plotly_js() -> str:
    """plotly.js, minified, from the installed plotly package (no network)."""
    from plotly.offline import get_plotlyjs

    return str(get_plotlyjs())


@functools.lru_cache(maxsize=1)
def packed_plotly() -> str:
    """:func:`plotly_js` gzip-compressed (level 9, no time stamp: the same bytes every run)
    and base64-encoded: the text a page carries."""
    packed = gzip.compress(plotly_js().encode("utf-8"), compresslevel=9, mtime=0)
    return base64.b64encode(packed).decode("ascii")


def library_html() -> str:
    """The head's packed library block and its loader."""
    return (f'<script type="application/gzip" id="{LIBRARY_ID}">{packed_plotly()}</script>'
            f"<script>{LOADER}</script>")
