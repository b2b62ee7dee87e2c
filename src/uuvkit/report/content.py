"""The content of a report, independent of how it is rendered (HTML or Markdown).

A report (:class:`ReportContent`, written by :class:`uuvkit.report.document.Report`) collects
tables, claims with verdicts, choices, figures, interactive views and provenance;
:meth:`~uuvkit.report.document.Report.write_html` and
:meth:`~uuvkit.report.document.Report.write_markdown` render the same content (the renderers
read this module's types, the report's writers call the renderers: no import ring). Everything is
taken from plain data, so a report can be built from result files alone::

    report = Report("Zakeri et al. (2016), reproduced")
    report.add_table("Table 7", "results/table7.csv")
    report.add_table("Table 7", rows, paper={"PID": {"env1": 0.014}}, key="controller")
    report.add_claim("IT2FLC < T1FLC < PID in J", True, {"J PID": 0.51, "J IT2": 0.20})
    report.add_choice("P", "diag(1, 1, 1, 0.1, 0.1, 0.1)", "the paper gives no P")
    report.add_figure("results/convergence.svg", caption="Fig. 14")
    report.add_view(scene_figure(scene_mapping, paths={"ICA": samples}), "env 3")
    report.set_provenance("uuvkit reproduce --quick", seeds={"table6": 1})
    report.write_html("results/report.html"); report.write_markdown("results/report.md")
"""

from __future__ import annotations

import datetime as _dt
import enum
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uuvkit.errors import InvalidInputError
from uuvkit.report.tables import Cell, Table, _cell, compare_with_paper, format_cell, slug


class Verdict(enum.Enum):
    """Outcome of checking one of the paper's claims against our numbers."""

    REPRODUCED = "reproduced"
    NOT_REPRODUCED = "not reproduced"
    #: decided by less than the claim's tolerance band (< 0.5 % for the paper's orderings)
    TIE = "tie"
    #: a statistical test with too few samples to reach its significance level at all
    UNDERPOWERED = "underpowered"
    NO_DATA = "no data"

    @classmethod
    def of(cls, outcome: Verdict | str | bool | None) -> Verdict:
        """A verdict from a test outcome: ``True`` reproduced, ``False`` not, ``None`` no data."""
        if isinstance(outcome, Verdict):
            return outcome
        if outcome is None:
            return cls.NO_DATA
        if isinstance(outcome, bool):
            return cls.REPRODUCED if outcome else cls.NOT_REPRODUCED
        for verdict in cls:
            if isinstance(outcome, str) and outcome.strip().lower() == verdict.value:
                return verdict
        known = ", ".join(repr(v.value) for v in cls)
        raise InvalidInputError(f"must be one of {known}, True, False or None, got {outcome!r}",
                                field="verdict")


@dataclass(frozen=True, kw_only=True)
class Alternative:
    """What a claim's verdict would be under another setting, shown beside the verdict (for
    example the best ICA variant in place of the paper's ICA); it never changes the verdict.

    Attributes
    ----------
    label
        The setting, in words ("best ICA variant: 'original'").
    verdict
        The verdict the claim's test gives under it.
    evidence
        ``(name, value)`` pairs that decide it, in order.
    note
        Anything more.
    """

    label: str
    verdict: Verdict
    evidence: tuple[tuple[str, Cell], ...] = ()
    note: str = ""


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, its verdict, and the numbers that decide it.

    Attributes
    ----------
    statement
        The claim in words ("ICA beats PSO and ABC on mean cost in env 2").
    verdict
        Reproduced, not reproduced, or no data.
    evidence
        ``(name, value)`` pairs that decide the verdict, in order.
    reference
        Where the paper makes it ("Table 6", "Fig. 14", "sec. 5").
    note
        Anything more (the tolerance used, why there is no data).
    alternative
        The verdict under another setting, shown beside this one (or None).
    """

    statement: str
    verdict: Verdict
    evidence: tuple[tuple[str, Cell], ...] = ()
    reference: str = ""
    note: str = ""
    alternative: Alternative | None = None


@dataclass(frozen=True)
class Choice:
    """A choice made where the paper is silent: what, its value, and why."""

    name: str
    value: str
    why: str


def _pairs(evidence: Mapping[str, Any] | None) -> tuple[tuple[str, Cell], ...]:
    return tuple((str(k), _cell(v)) for k, v in (evidence or {}).items())


#: Image types a report embeds, by file ending.
MEDIA_TYPES = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg",
               ".jpeg": "image/jpeg"}


@dataclass(frozen=True)
class Figure:
    """A static image embedded in the report.

    Attributes
    ----------
    title
        Title shown above it.
    media_type
        ``image/png``, ``image/svg+xml`` or ``image/jpeg``.
    data
        The image file's bytes.
    caption
        Text shown below it.
    path
        The file it came from, if any (Markdown links to it instead of writing a copy).
    """

    title: str
    media_type: str
    data: bytes
    caption: str = ""
    path: str | None = None

    @property
    def extension(self) -> str:
        """File ending for the media type (``.png``)."""
        return {v: k for k, v in MEDIA_TYPES.items() if k != ".jpeg"}[self.media_type]


#: plotly trace types drawn without WebGL (a view of only these is a 2-D plot).
TWO_D_TRACES = frozenset({"scatter", "contour", "heatmap", "bar", "histogram", "box"})


@dataclass(frozen=True)
class View:
    """An interactive plotly figure, kept as its JSON (``{"data": [...], "layout": {...}}``).

    Attributes
    ----------
    webgl
        True for a 3-D view (the page's self-check wants a WebGL canvas in it); False for a
        2-D plot (chart view, time plots).
    fill
        True: sized to the browser window (the picture a review page opens on).
    """

    title: str
    spec: str
    caption: str = ""
    webgl: bool = True
    fill: bool = False


@dataclass(frozen=True)
class Provenance:
    """How to make the report again: the command, seeds, software, machine and time."""

    command: str
    seeds: tuple[tuple[str, Cell], ...] = ()
    environment: tuple[tuple[str, str], ...] = ()
    created: str = ""


@dataclass
class ReportContent:
    """What a report holds, under construction; :class:`uuvkit.report.document.Report` adds
    the writers (see the module docstring for a tour).

    Attributes
    ----------
    title
        Title of the page.
    introduction
        A paragraph under the title.
    """

    title: str
    introduction: str = ""
    tables: list[Table] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)
    choices: list[Choice] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    views: list[View] = field(default_factory=list)
    provenance: Provenance | None = None
    #: ``"report"`` (table of contents, verdicts first) or ``"review"`` (one result: the
    #: pictures first, then the summary in words, then the details)
    layout: str = "report"
    #: Sentences in words and units, shown under the first picture of a review page.
    summary: list[str] = field(default_factory=list)
    #: ``(state, text)`` shown before everything (check-mission / fly: ``"safe"`` or
    #: ``"unsafe"`` and the verdict in words), or None.
    banner: tuple[str, str] | None = None
    #: Names of tables a review page shows under its summary, before the other pictures (the
    #: legs of check-mission and fly), not among the details.
    lead_tables: list[str] = field(default_factory=list)

    def add_table(
        self,
        name: str,
        rows: Sequence[Mapping[str, Any]] | str | os.PathLike[str] | Table,
        *,
        columns: Sequence[str] | None = None,
        paper: Mapping[str, Mapping[str, float | None]] | None = None,
        key: str | None = None,
        caption: str = "",
    ) -> Table:
        """Add a table from mappings, a CSV file path, or a ready :class:`Table`.

        With ``paper`` (row name -> column -> the paper's value) and ``key`` (the column that
        names rows), the table shows paper, ours and their difference for each quantity the
        paper gives (:func:`uuvkit.report.tables.compare_with_paper`).
        """
        if isinstance(rows, Table):
            table = rows
        else:
            source = None
            if isinstance(rows, str | os.PathLike):
                loaded = Table.from_csv(name, rows)
                source, rows = loaded.source, loaded.as_dicts()
            if paper is not None:
                if key is None:
                    raise InvalidInputError("needed with paper=", field="key")
                table = compare_with_paper(name, rows, paper, key=key, columns=columns,
                                           caption=caption, source=source)
            else:
                table = Table.from_rows(name, rows, columns=columns, caption=caption,
                                        source=source)
        if any(slug(t.name) == slug(table.name) for t in self.tables):
            raise InvalidInputError(f"a table named {table.name!r} is already in the report",
                                    field="name")
        self.tables.append(table)
        return table

    def add_claim(
        self,
        statement: str,
        verdict: Verdict | str | bool | None,
        evidence: Mapping[str, Any] | None = None,
        *,
        reference: str = "",
        note: str = "",
        alternative: tuple[str, Verdict | str | bool | None, Mapping[str, Any] | None, str]
        | None = None,
    ) -> Claim:
        """Add a claim; ``verdict`` as :meth:`Verdict.of` reads it. ``alternative`` is
        ``(label, verdict, evidence, note)`` of the same test under another setting
        (:class:`Alternative`), shown beside the verdict."""
        other = None
        if alternative is not None:
            label, outcome, other_evidence, other_note = alternative
            other = Alternative(label=str(label), verdict=Verdict.of(outcome),
                                evidence=_pairs(other_evidence), note=str(other_note))
        claim = Claim(
            statement=statement,
            verdict=Verdict.of(verdict),
            evidence=_pairs(evidence),
            reference=reference,
            note=note,
            alternative=other,
        )
        self.claims.append(claim)
        return claim

    def add_choice(self, name: str, value: Any, why: str) -> Choice:
        """Add a choice made where the paper is silent (``value`` shown as text)."""
        text = format_cell(_cell(value)) if not isinstance(value, list | tuple) else (
            "[" + ", ".join(format_cell(_cell(v)) for v in value) + "]"
        )
        choice = Choice(name=name, value=text, why=why)
        self.choices.append(choice)
        return choice

    def add_figure(self, figure: Any, *, title: str | None = None, caption: str = "") -> Figure:
        """Add a static figure: a PNG/SVG/JPEG file path, or a matplotlib figure (as SVG)."""
        if isinstance(figure, str | os.PathLike):
            from uuvkit.io import read_bytes

            path = Path(figure)
            media_type = MEDIA_TYPES.get(path.suffix.lower())
            if media_type is None:
                raise InvalidInputError(
                    f"not an image this report embeds (endings: {', '.join(MEDIA_TYPES)})",
                    source=str(path),
                )
            item = Figure(title=title or path.stem, media_type=media_type,
                          data=read_bytes(path), caption=caption, path=str(path))
        elif hasattr(figure, "savefig"):
            import io

            buffer = io.BytesIO()
            figure.savefig(buffer, format="svg", bbox_inches="tight")
            item = Figure(title=title or f"Figure {len(self.figures) + 1}",
                          media_type="image/svg+xml", data=buffer.getvalue(), caption=caption)
        else:
            raise InvalidInputError(
                f"must be an image file path or a matplotlib figure, got {type(figure).__name__}",
                field="figure",
            )
        self.figures.append(item)
        return item

    def add_view(self, figure: Any, title: str, *, caption: str = "", fill: bool = False
                 ) -> View:
        """Add an interactive view: a plotly figure (or its ``{"data", "layout"}`` dict); 3-D
        when it has a ``scene`` or a 3-D trace (WebGL), else a 2-D plot. ``fill``: sized to
        the window (the picture a review page opens on)."""
        from plotly.utils import PlotlyJSONEncoder

        spec = figure.to_plotly_json() if hasattr(figure, "to_plotly_json") else figure
        if not isinstance(spec, Mapping) or "data" not in spec:
            raise InvalidInputError("must be a plotly figure or a dict with 'data'",
                                    field="figure")
        # a 2-D plot is one whose traces are all 2-D; anything else wants a WebGL canvas
        webgl = "scene" in (spec.get("layout") or {}) or not spec["data"] or any(
            t.get("type", "scatter") not in TWO_D_TRACES for t in spec["data"])
        view = View(title=title, spec=json.dumps(spec, cls=PlotlyJSONEncoder), caption=caption,
                    webgl=webgl, fill=fill)
        self.views.append(view)
        return view

    def set_provenance(
        self,
        command: str,
        seeds: Mapping[str, Any] | None = None,
        environment: Mapping[str, str] | None = None,
    ) -> Provenance:
        """Record the command that reproduces the report, its seeds, and the software/machine
        (:func:`uuvkit.report.environment.environment_info` unless given)."""
        if environment is None:
            from uuvkit.report.environment import environment_info

            environment = environment_info()
        self.provenance = Provenance(
            command=command,
            seeds=tuple((str(k), _cell(v)) for k, v in (seeds or {}).items()),
            environment=tuple((str(k), str(v)) for k, v in environment.items()),
            created=_dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
        )
        return self.provenance

    def verdict_counts(self) -> dict[Verdict, int]:
        """How many claims have each verdict."""
        return {v: sum(c.verdict is v for c in self.claims) for v in Verdict}
