"""One self-contained HTML page from a :class:`~uuvkit.report.document.Report`.

The page opens offline and makes no network request: styles are inline, images are data URIs,
plotly.js is inlined once in the head, gzip-packed (only if the page has views;
:mod:`uuvkit.report.library`), and a Content Security
Policy forbids loading anything from elsewhere (so a stray reference fails loudly instead of
phoning out). Each view's figure is a JSON block (``<script type="application/json">``) that one
small script plots.

A self-check at the end of the page records what went wrong while it loaded (script errors,
``console.error``, blocked or failed loads, views without a WebGL canvas) into the hidden
element ``#uuvkit-status`` (``data-state`` = ``ready`` or ``error``, JSON text), and tells the
reader in place when a view cannot be drawn. The browser tests read that element.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Iterable

from uuvkit.report.content import Claim, Figure, Provenance, ReportContent, Verdict, View
from uuvkit.report.library import library_html
from uuvkit.report.tables import Cell, Table, cell_names, exact_cell, format_cell, slug

#: No network at all: only inline scripts/styles and data:/blob: images. plotly compiles its
#: WebGL shaders with ``new Function`` (hence 'unsafe-eval').
CONTENT_SECURITY_POLICY = (
    "default-src 'none'; script-src 'unsafe-inline' 'unsafe-eval'; style-src 'unsafe-inline'; "
    "img-src data: blob:; font-src data:; worker-src blob:; connect-src data: blob:"
)

_STYLE = """
:root { --ink: #1f2430; --muted: #5b6374; --line: #d9dde5; --paper: #ffffff; --band: #f5f7fa;
  --ok: #1d7f45; --bad: #b42318; --none: #6b7280; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--ink); background: var(--paper);
  font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, Arial, sans-serif; }
header { padding: 28px 32px 12px; border-bottom: 1px solid var(--line); background: var(--band); }
header h1 { margin: 0 0 6px; font-size: 26px; }
nav a { margin-right: 16px; color: #2451a6; text-decoration: none; }
main { padding: 8px 32px 48px; }
body.review header { padding: 8px 20px 6px; }
body.review header h1 { font-size: 19px; margin: 0 0 2px; }
body.review main { padding: 4px 20px 40px; }
.uuvkit-view.fill { height: calc(100vh - 110px); min-height: 420px; }
body.has-banner .uuvkit-view.fill { height: calc(100vh - 180px); }
details.section > summary { cursor: pointer; list-style: revert; }
details.section > summary h2 { display: inline-block; margin: 28px 0 4px; font-size: 21px; }
ul.summary { font-size: 16px; margin: 10px 0 4px; padding-left: 20px; }
.banner { padding: 10px 16px; margin: 8px 0; border-radius: 6px; font-size: 18px;
  font-weight: 600; color: #fff; }
.banner.safe { background: var(--ok); } .banner.unsafe { background: var(--bad); }
.badge.tie, .badge.underpowered { background: #a15c00; }
.explain { color: var(--muted); font-size: 13px; }
section > h2 { margin-top: 36px; border-bottom: 1px solid var(--line); padding-bottom: 4px; }
h3 { margin: 24px 0 4px; font-size: 17px; }
.caption, .source, figcaption, .muted { color: var(--muted); }
.scroll { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; margin: 8px 0 4px; font-variant-numeric: tabular-nums; }
th, td { border-bottom: 1px solid var(--line); padding: 4px 10px; text-align: left;
  vertical-align: top; }
th { background: var(--band); font-weight: 600; }
.scroll > table th { min-width: 4.5em; }
td.num { text-align: right; white-space: nowrap; }
tbody tr:hover { background: #fafbfd; }
.badge { display: inline-block; padding: 1px 8px; border-radius: 10px; color: #fff;
  font-size: 13px; white-space: nowrap; }
.badge.reproduced { background: var(--ok); } .badge.not-reproduced { background: var(--bad); }
.badge.no-data { background: var(--none); }
ul.evidence { margin: 0; padding-left: 18px; }
#claims-table td:nth-child(4) { min-width: 17em; }
.alternative, .alternative-note, .alternative-evidence { margin-top: 6px; font-size: 13px; }
figure { margin: 16px 0 28px; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
.uuvkit-view { width: 100%; border: 1px solid var(--line); }
.no-webgl { padding: 12px; color: var(--bad); }
pre { background: var(--band); padding: 10px 12px; overflow-x: auto; }
code { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; font-size: 13px; }
"""

# Installed before any other script so that nothing that goes wrong is missed.
_COLLECTOR = """
(function () {
  var errors = [], warnings = [];
  window.__uuvkit = {errors: errors, warnings: warnings};
  function text(x) { return String(x && x.stack ? x.stack : x).slice(0, 400); }
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && (t.src || t.href)) {
      errors.push('failed to load ' + (t.src || t.href));
    } else {
      errors.push('script error: ' + e.message + ' (' + e.filename + ':' + e.lineno + ')');
    }
  }, true);
  window.addEventListener('unhandledrejection', function (e) {
    errors.push('unhandled: ' + text(e.reason));
  });
  document.addEventListener('securitypolicyviolation', function (e) {
    errors.push('blocked ' + e.blockedURI + ' (' + e.violatedDirective + ')');
  });
  ['error', 'warn'].forEach(function (level) {
    var original = console[level];
    console[level] = function () {
      (level === 'error' ? errors : warnings).push(
        'console.' + level + ': ' + Array.prototype.map.call(arguments, text).join(' '));
      return original.apply(console, arguments);
    };
  });
})();
"""

_RENDERER = """
(function () {
  var state = window.__uuvkit, status = document.getElementById('uuvkit-status');
  var views = Array.prototype.slice.call(document.querySelectorAll('.uuvkit-view'));
  var library = window.__uuvkitLibrary || Promise.resolve(), reason = '';
  library.catch(function (err) {
    reason = String(err && err.message ? err.message : err);
    state.errors.push('plotting library: ' + reason);
  }).then(draw);
  function draw() {
  var jobs = views.map(function (el) {
    try {
      var spec = JSON.parse(document.getElementById(el.getAttribute('data-spec')).textContent);
      return Plotly.newPlot(el, spec.data, spec.layout || {},
        {responsive: true, displaylogo: false}).catch(function (err) {
        state.errors.push('view ' + el.id + ': ' + err);
      });
    } catch (err) {
      state.errors.push('view ' + el.id + ': ' + err);
      return Promise.resolve();
    }
  });
  Promise.all(jobs).then(function () {
    var canvases = views.map(function (el) {
      var n = el.querySelectorAll('.gl-container canvas').length;
      var webgl = el.getAttribute('data-webgl') === '1';
      if ((webgl && n === 0) || (reason && !el.querySelector('.main-svg'))) {
        var note = document.createElement('p');
        note.className = 'no-webgl';
        note.textContent = 'This view could not be drawn: ' + (reason ||
          'it needs WebGL and JavaScript') + '.';
        el.appendChild(note);
      }
      return n;
    });
    var external = performance.getEntriesByType('resource').map(function (e) { return e.name; })
      .filter(function (name) { return !/^(data|blob|about):/.test(name); });
    var ok = state.errors.length === 0 && external.length === 0 &&
      canvases.every(function (n, i) {
        return n > 0 || views[i].getAttribute('data-webgl') !== '1'; });
    status.textContent = JSON.stringify({views: views.length, canvases: canvases,
      errors: state.errors, warnings: state.warnings, external: external});
    status.setAttribute('data-state', ok ? 'ready' : 'error');
  });
  }
})();
"""


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def script_json(text: str) -> str:
    """JSON text made safe inside ``<script>``: no ``</script>`` or ``<!--`` can appear."""
    return text.replace("<", "\\u003c")


def _is_number(value: Cell) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


_NUMERIC = ' class="num"'


def _breakable(name: str) -> str:
    """A column name that may wrap after its underscores and spaces (``<wbr>``), so that a
    table of long snake_case names is as wide as its numbers, not its headings."""
    return "_<wbr>".join(_e(part) for part in name.split("_"))


def render_table(table: Table) -> str:
    """A table as HTML; every cell carries ``data-column`` and its exact ``data-value``."""
    head = "".join(f'<th data-column="{_e(c)}">{_breakable(c)}</th>' for c in table.columns)
    body = []
    for row, names in zip(table.rows, cell_names(table), strict=True):
        cells = "".join(
            f'<td data-column="{_e(c)}" data-value="{_e(exact_cell(v))}"'
            f'{_NUMERIC if _is_number(v) else ""}>{_e(format_cell(v, name))}</td>'
            for c, v, name in zip(table.columns, row, names, strict=True)
        )
        body.append(f"<tr>{cells}</tr>")
    source = (f'<p class="source">From <code>{_e(table.source)}</code>.</p>'
              if table.source else "")
    caption = f'<p class="caption">{_e(table.caption)}</p>' if table.caption else ""
    attrs = f'data-table="{_e(table.name)}"'
    if table.source:
        attrs += f' data-source="{_e(table.source)}"'
    return (
        f'<div class="table-block" id="table-{slug(table.name)}"><h3>{_e(table.name)}</h3>'
        f'{caption}<div class="scroll"><table {attrs}><thead><tr>{head}</tr></thead>'
        f'<tbody>{"".join(body)}</tbody></table></div>{source}</div>'
    )


def _badge(verdict: Verdict) -> str:
    return f'<span class="badge {slug(verdict.value)}">{_e(verdict.value)}</span>'


def _evidence_items(evidence: Iterable[tuple[str, Cell]]) -> str:
    return "".join(
        f'<li><span class="name">{_e(k)}</span> = '
        f'<span class="value" data-value="{_e(exact_cell(v))}">{_e(format_cell(v, k))}</span></li>'
        for k, v in evidence
    )


def render_claims(claims: Iterable[Claim]) -> str:
    """The claims as a table: claim, where, verdict, deciding numbers, note. A claim's
    alternative (the verdict under another setting) is shown under its verdict, with its
    numbers and note below the claim's own."""
    rows = []
    for claim in claims:
        evidence = f'<ul class="evidence">{_evidence_items(claim.evidence)}</ul>'
        verdict, note = _badge(claim.verdict), _e(claim.note)
        alt = claim.alternative
        if alt is not None:
            verdict += (f'<div class="alternative" data-verdict="{_e(alt.verdict.value)}">'
                        f'{_e(alt.label)}: {_badge(alt.verdict)}</div>')
            evidence += (f'<div class="alternative-evidence"><span class="muted">'
                         f'{_e(alt.label)}:</span><ul class="evidence">'
                         f"{_evidence_items(alt.evidence)}</ul></div>")
            if alt.note:
                note += f'<div class="alternative-note">{_e(alt.label)}: {_e(alt.note)}</div>'
        rows.append(
            f'<tr class="claim" data-verdict="{_e(claim.verdict.value)}">'
            f"<td>{_e(claim.statement)}</td><td>{_e(claim.reference)}</td>"
            f"<td>{verdict}</td><td>{evidence}</td><td>{note}</td></tr>"
        )
    return (
        '<div class="scroll"><table id="claims-table"><thead><tr><th>claim</th><th>in the paper'
        "</th><th>verdict</th><th>deciding numbers</th><th>note</th></tr></thead>"
        f'<tbody>{"".join(rows)}</tbody></table></div>'
    )


def render_figure(figure: Figure, index: int) -> str:
    """A static figure as an ``<img>`` with a data URI (SVG ids cannot clash that way); a PNG
    is embedded with a 256-colour palette (:func:`uuvkit.report.images.compact_png`)."""
    from uuvkit.report.images import compact_png

    raw = compact_png(figure.data) if figure.media_type == "image/png" else figure.data
    data = base64.b64encode(raw).decode("ascii")
    caption = f"<figcaption>{_e(figure.caption)}</figcaption>" if figure.caption else ""
    return (
        f'<figure id="figure-{index}"><h3>{_e(figure.title)}</h3>'
        f'<img alt="{_e(figure.title)}" src="data:{figure.media_type};base64,{data}">'
        f"{caption}</figure>"
    )


def render_view(view: View, index: int) -> str:
    """A view's placeholder ``<div>`` and its figure JSON; the renderer script plots it.

    A ``fill`` view is sized to the window by the page's style (its figure's own height is
    dropped, so plotly follows the box)."""
    spec = view.spec
    layout = json.loads(spec).get("layout", {})
    height = layout.get("height", 620)
    caption = f"<figcaption>{_e(view.caption)}</figcaption>" if view.caption else ""
    if view.fill:
        whole = json.loads(spec)
        whole.setdefault("layout", {}).pop("height", None)
        whole["layout"]["autosize"] = True
        spec, size, title = json.dumps(whole), "", ""
    else:
        size, title = f' style="height:{int(height)}px"', f"<h3>{_e(view.title)}</h3>"
    return (
        f'<figure class="view-block">{title}'
        f'<div class="uuvkit-view{" fill" if view.fill else ""}" id="view-{index}" '
        f'data-spec="view-spec-{index}" data-webgl="{int(view.webgl)}" '
        f'data-title="{_e(view.title)}"{size}></div>{caption}'
        f'<script type="application/json" id="view-spec-{index}">{script_json(spec)}'
        "</script></figure>"
    )


def _pairs_table(pairs: Iterable[tuple[str, Cell]], id_: str, names: tuple[str, str]) -> str:
    rows = "".join(
        f'<tr><th scope="row">{_e(k)}</th><td data-value="{_e(exact_cell(v))}">'
        f"{_e(format_cell(v, k))}</td></tr>"
        for k, v in pairs
    )
    return (f'<table id="{id_}"><thead><tr><th>{_e(names[0])}</th><th>{_e(names[1])}</th>'
            f"</tr></thead><tbody>{rows}</tbody></table>")


def render_provenance(provenance: Provenance) -> str:
    """Command, seeds, software and machine."""
    seeds = (_pairs_table(provenance.seeds, "seeds-table", ("run", "seed"))
             if provenance.seeds else '<p class="muted">No seeds recorded.</p>')
    return (
        f"<h3>Command</h3><pre><code>{_e(provenance.command)}</code></pre>"
        f"<h3>Seeds</h3>{seeds}"
        f"<h3>Software and machine</h3>"
        f"{_pairs_table(provenance.environment, 'environment-table', ('what', 'version'))}"
        + (f'<p class="muted">Made {_e(provenance.created)}.</p>' if provenance.created else "")
    )


def _summary(report: ReportContent) -> str:
    if not report.claims:
        return ""
    counts = report.verdict_counts()
    # tie and underpowered are named only when they occur
    parts = ", ".join(f"{n} {v.value}" for v, n in counts.items()
                      if n or v.value in ("reproduced", "not reproduced", "no data"))
    return f'<p id="claims-summary">{len(report.claims)} claims checked: {_e(parts)}.</p>'


def _sections(report: ReportContent) -> list[tuple[str, str, str]]:
    """``(id, heading, body)`` of a page's sections, in the order of its layout."""
    sections: list[tuple[str, str, str]] = []
    if report.claims:
        sections.append(("claims", "The paper's claims", _summary(report)
                         + render_claims(report.claims)))
    views = ("views", "Interactive views",
             '<p class="muted">Drag to rotate, scroll to zoom, hover for values; '
             "click a legend entry to hide it.</p>"
             + "".join(render_view(v, i) for i, v in enumerate(report.views, 1)))
    if report.views and report.layout != "review":
        sections.append(views)
    details = [t for t in report.tables
               if report.layout != "review" or t.name not in report.lead_tables]
    if details:
        sections.append(("tables", "Tables" if report.layout != "review" else "Details",
                         "".join(render_table(t) for t in details)))
    if report.figures:
        sections.append(("figures", "Figures", "".join(
            render_figure(f, i) for i, f in enumerate(report.figures, 1))))
    if report.choices:
        rows = "".join(f"<tr><td>{_e(c.name)}</td><td><code>{_e(c.value)}</code></td>"
                       f"<td>{_e(c.why)}</td></tr>" for c in report.choices)
        sections.append(("choices", "Choices where the paper is silent",
                         '<div class="scroll"><table id="choices-table"><thead><tr><th>what</th>'
                         f"<th>value</th><th>why</th></tr></thead><tbody>{rows}</tbody></table>"
                         "</div>"))
    if report.provenance is not None:
        sections.append(("provenance", "How to reproduce", render_provenance(report.provenance)))
    return sections


def _lead(report: ReportContent) -> str:
    """What a review page opens on: the verdict banner, the first picture, the summary in
    words and the lead tables (legs), then the other pictures."""
    if report.layout != "review":
        return ""
    out = ""
    if report.banner is not None:
        state, text = report.banner
        out += f'<p class="banner {_e(slug(state))}" id="verdict">{_e(text)}</p>'
    views = [render_view(v, i) for i, v in enumerate(report.views, 1)]
    # the first picture, then the result in words, then the other pictures (chart, plots)
    out += "".join(views[:1])
    if report.summary:
        out += ('<ul class="summary" id="summary">'
                + "".join(f"<li>{_e(line)}</li>" for line in report.summary) + "</ul>")
    out += "".join(render_table(t) for t in report.tables if t.name in report.lead_tables)
    return out + "".join(views[1:])


def render_html(report: ReportContent) -> str:
    """The whole page as text: a table of contents and collapsible sections (``<details>``,
    open), after a review page's pictures and summary."""
    sections = _sections(report)
    nav = "".join(f'<a href="#{sid}">{_e(heading)}</a>' for sid, heading, _ in sections)
    body = "".join(f'<details class="section" id="{sid}" open><summary><h2>{_e(heading)}</h2>'
                   f"</summary>{content}</details>" for sid, heading, content in sections)
    intro = f"<p>{_e(report.introduction)}</p>" if report.introduction else ""
    if report.layout == "review":  # the picture, not the file names, comes first
        intro = ""
        body += (f'<p class="source muted">{_e(report.introduction)}</p>'
                 if report.introduction else "")
    library = library_html() if report.views else ""
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f'<meta http-equiv="Content-Security-Policy" content="{CONTENT_SECURITY_POLICY}">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_e(report.title)}</title><style>{_STYLE}</style>"
        f"<script>{_COLLECTOR}</script>{library}</head>\n"
        f'<body class="{_e(report.layout)}{" has-banner" if report.banner else ""}">'
        f'<header><h1>{_e(report.title)}</h1>{intro}<nav id="toc">{nav}</nav></header>'
        f"<main>{_lead(report)}{body}</main>"
        '<div id="uuvkit-status" hidden data-state="pending"></div>'
        f"<script>{_RENDERER}</script></body></html>\n"
    )
