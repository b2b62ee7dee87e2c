"""The report's content and its HTML / Markdown renderings (without a browser)."""

from __future__ import annotations

import base64
import csv
import json
import platform
import re
from html.parser import HTMLParser

import matplotlib
import numpy as np
import pytest

from uuvkit.errors import InvalidInputError
from uuvkit.report import Report, Verdict, scene_figure
from uuvkit.report.environment import environment_info
from uuvkit.report.library import packed_plotly

matplotlib.use("Agg")

SCENE = {
    "name": "two-cylinders",
    "start": [0.5, 0.5, -10.5],
    "goal": [10.0, 0.5, -10.5],
    "bounds": {"min": [0.0, -10.0, -20.0], "max": [11.0, 13.0, 0.0]},
    "obstacles": [{"type": "cylinder", "center": [3.0, 1.0, 0.0], "radius": 1.5}],
}


def test_verdict_of():
    assert Verdict.of(True) is Verdict.REPRODUCED
    assert Verdict.of(False) is Verdict.NOT_REPRODUCED
    assert Verdict.of(None) is Verdict.NO_DATA
    assert Verdict.of("Not Reproduced") is Verdict.NOT_REPRODUCED
    with pytest.raises(InvalidInputError, match="must be one of") as info:
        Verdict.of("maybe")
    assert info.value.field == "verdict"


class Attributes(HTMLParser):
    """Every (tag, attributes) of a page, and the text of each <script>."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.scripts: list[tuple[dict[str, str | None], str]] = []
        self._in_script: dict[str, str | None] | None = None

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._in_script = dict(attrs)
            self.scripts.append((self._in_script, ""))

    def handle_data(self, data):
        if self._in_script is not None:
            attrs, text = self.scripts[-1]
            self.scripts[-1] = (attrs, text + data)

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_script = None


def parse(page: str) -> Attributes:
    parser = Attributes()
    parser.feed(page)
    return parser


def small_report(tmp_path, with_view=True) -> tuple[Report, list[list[str]]]:
    rows = [["algorithm", "best", "mean", "PR"], ["ICA", "10.0312", "10.4", "0.92"],
            ["PSO", "10.61", "1e10", "0.04"]]
    csv_path = tmp_path / "table6.csv"
    with csv_path.open("w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    report = Report("A <test> report", introduction="Synthetic & small.")
    report.add_table("Table 6, env 2", csv_path, caption="from the runner")
    report.add_table("Table 7", [{"controller": "PID", "env2": 0.6}], key="controller",
                     paper={"PID": {"env2": 0.514}})
    report.add_claim("ICA beats PSO on mean cost", True, {"ICA mean": 10.4, "PSO mean": 1e10},
                     reference="Table 6")
    report.add_claim("Signals settle within 2 s", None, note="not measured")
    report.add_choice("ICA revolution rate", 0.3, "Table 5 is lost")
    report.add_choice("P", [1, 1, 1, 0.1], "the paper gives none")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    report.add_figure(fig, title="Fig. 14", caption="convergence")
    plt.close(fig)
    if with_view:
        t = np.linspace(0, 1, 50)
        path = np.stack([0.5 + 9.5 * t, 0.5 + 3 * np.sin(np.pi * t), -10.5 + 0 * t], axis=1)
        report.add_view(scene_figure(SCENE, {"</script><b>ICA": path}), "env 2")
    report.set_provenance("uuvkit reproduce --quick --out results", seeds={"table6": 7})
    return report, rows


def test_html_tables_carry_the_csv_values(tmp_path, tables_of):
    report, rows = small_report(tmp_path, with_view=False)
    page = report.write_html(tmp_path / "report.html").read_text()
    tables = tables_of(page)
    assert set(tables) >= {"Table 6, env 2", "Table 7"}
    got = [[(c, float(v) if c != "algorithm" else v) for c, v, _ in r]
           for r in tables["Table 6, env 2"]]
    want = [[(c, float(v) if c != "algorithm" else v) for c, v in zip(rows[0], r, strict=True)]
            for r in rows[1:]]
    assert got == want
    table7 = dict((c, v) for c, v, _ in tables["Table 7"][0])
    assert float(table7["env2 paper"]) == 0.514 and float(table7["env2 ours"]) == 0.6
    assert float(table7["env2 ours - paper"]) == 0.6 - 0.514


def test_html_is_self_contained_and_escapes_text(tmp_path):
    report, _ = small_report(tmp_path)
    page = report.write_html(tmp_path / "report.html").read_text()
    parsed = parse(page)
    # nothing is fetched: no src/href to anything but a data URI or an in-page anchor
    for tag, attrs in parsed.tags:
        for name in ("src", "href"):
            value = attrs.get(name)
            if value is not None:
                assert value.startswith(("data:", "#")), (tag, name, value)
    csp = [a for t, a in parsed.tags if t == "meta" and a.get("http-equiv")]
    assert csp and "default-src 'none'" in (csp[0]["content"] or "")
    assert "<title>A &lt;test&gt; report</title>" in page
    # plotly.js inlined exactly once, whatever the number of views
    assert page.count(packed_plotly()[:2000]) == 1
    # the view's JSON survives a hostile path name and parses back to the figure
    specs = [text for attrs, text in parsed.scripts if attrs.get("type") == "application/json"]
    assert len(specs) == 1
    figure = json.loads(specs[0])
    names = [trace.get("name") for trace in figure["data"]]
    assert "</script><b>ICA" in names
    assert figure["layout"]["scene"]["aspectmode"] == "manual"  # true proportions, set


def test_html_without_views_has_no_plotly(tmp_path):
    report, _ = small_report(tmp_path, with_view=False)
    page = report.write_html(tmp_path / "report.html").read_text()
    assert packed_plotly()[:2000] not in page
    assert len(page) < 200_000


def test_html_claims_choices_figures_and_provenance(tmp_path):
    report, _ = small_report(tmp_path)
    page = report.write_html(tmp_path / "report.html").read_text()
    verdicts = re.findall(r'<tr class="claim" data-verdict="([^"]+)"', page)
    assert verdicts == ["reproduced", "no data"]
    assert "2 claims checked: 1 reproduced, 0 not reproduced, 1 no data." in page  # no tie
    assert 'data-value="10000000000.0">1.00e+10<' in page  # evidence keeps its exact value
    assert "<code>[1, 1, 1, 0.1]</code>" in page
    assert "uuvkit reproduce --quick --out results" in page
    assert platform.python_version() in page
    images = re.findall(r'src="data:image/svg\+xml;base64,([^"]+)"', page)
    assert len(images) == 1
    assert base64.b64decode(images[0]).lstrip().startswith(b"<?xml")


def test_png_figure_embedded_byte_for_byte(tmp_path):
    png = (b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    (tmp_path / "fig.png").write_bytes(png)
    report = Report("r")
    figure = report.add_figure(tmp_path / "fig.png", caption="c")
    assert figure.media_type == "image/png" and figure.title == "fig"
    page = report.write_html(tmp_path / "r.html").read_text()
    encoded = re.search(r'src="data:image/png;base64,([^"]+)"', page).group(1)
    assert base64.b64decode(encoded) == png


def test_bad_figure_and_duplicate_table_refused(tmp_path):
    report = Report("r")
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(InvalidInputError, match="not an image") as info:
        report.add_figure(tmp_path / "notes.txt")
    assert info.value.source.endswith("notes.txt")
    with pytest.raises(InvalidInputError, match="matplotlib figure"):
        report.add_figure(42)
    report.add_table("Table 7", [{"a": 1}])
    with pytest.raises(InvalidInputError, match="already"):
        report.add_table("table 7", [{"a": 2}])
    with pytest.raises(InvalidInputError) as info:
        report.add_table("x", [{"a": 1}], paper={"1": {"a": 2}})
    assert info.value.field == "key"


def test_markdown_has_the_same_content(tmp_path):
    report, rows = small_report(tmp_path)
    png = tmp_path / "figs" / "track.png"
    png.parent.mkdir()
    png.write_bytes(b"\x89PNG\r\n\x1a\n")
    report.add_figure(png, title="Fig. 16")
    out = report.write_markdown(tmp_path / "out" / "report.md")
    text = out.read_text()
    assert "| algorithm | best | mean | PR |" in text
    assert "| ICA | 10.03 | 10.4 | 0.92 |" in text
    assert "| PSO | 10.61 | 1.00e+10 | 0.04 |" in text
    assert "| Signals settle within 2 s |  | **no data** |  | not measured |" in text
    assert "| P | `[1, 1, 1, 0.1]` | the paper gives none |" in text
    assert "![Fig. 16](../figs/track.png)" in text  # a file figure is linked, not copied
    link = re.search(r"!\[Fig\. 14\]\((figures/[^)]+\.svg)\)", text).group(1)
    assert (out.parent / link).read_bytes() == report.figures[0].data
    assert "- env 2" in text and "uuvkit reproduce --quick --out results" in text
    assert not list(out.parent.glob(".*.tmp"))  # atomic writes leave no temporary file


def test_environment_info_names_versions_and_cpus():
    import numpy

    info = environment_info()
    assert info["numpy"] == numpy.__version__
    assert info["python"].endswith(platform.python_version())
    assert int(info["cpus"]) >= 1
    assert {"numba", "scipy", "platform", "machine", "processor"} <= set(info)


def test_plotly_is_carried_gzip_packed_and_unpacks_to_the_library():
    import gzip

    from uuvkit.report.library import library_html, plotly_js

    packed = packed_plotly()
    assert gzip.decompress(base64.b64decode(packed)).decode("utf-8") == plotly_js()
    assert packed == packed_plotly.__wrapped__()  # the same bytes every time (no time stamp)
    # a view page pays about 2 MB for plotly, not the 4.8 MB of the plain library
    assert len(library_html()) < 0.45 * len(plotly_js())


def test_png_figures_are_embedded_with_a_palette_and_look_the_same(tmp_path):
    import io

    import matplotlib.pyplot as plt
    from PIL import Image

    from uuvkit.report.images import compact_png

    fig, ax = plt.subplots(figsize=(6, 4))
    for k in range(6):
        ax.plot(np.linspace(0, 1, 200), np.sin(np.linspace(0, 6, 200) + k), label=f"s{k}")
    ax.legend()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120)
    plt.close(fig)
    original = buffer.getvalue()
    small = compact_png(original)
    assert len(small) < 0.6 * len(original)
    a = np.asarray(Image.open(io.BytesIO(original)).convert("RGB"), dtype=float)
    b = np.asarray(Image.open(io.BytesIO(small)).convert("RGB"), dtype=float)
    assert a.shape == b.shape and np.abs(a - b).mean() < 2.0  # of 255: the same picture
    assert compact_png(b"GIF89a...") == b"GIF89a..."  # not a PNG: as it came
    clear = io.BytesIO()  # transparency would be lost: as it came
    Image.new("RGBA", (40, 30), (10, 20, 30, 0)).save(clear, format="PNG")
    assert compact_png(clear.getvalue()) == clear.getvalue()
