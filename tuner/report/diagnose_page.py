"""The page of a diagnosis: the verdict (place and shape), the ladder (holdout gap after each rung
against the baseline and the noise floor), the restoring-force pictures the shapes were read from (the
fitted total force of each place against the baseline's), and every candidate in a table."""

from __future__ import annotations

from .figures import COLORS, TEMPLATE, none_to_nan
from .html import Section, page, table


def ladder_rows(doc: dict):
    """(headers, rows): the holdout gap after each rung, overall and per record."""
    b, v = doc["baseline"], doc["verdict"]
    records = list(b.get("per_record_gap", {}))
    heads = ("rung", "holdout gap [-]", *[f"{r} [-]" for r in records], "place", "shape")
    rows = [("baseline", b["holdout_gap"], *[b["per_record_gap"][r] for r in records], "", "")]
    for e in v.get("effects", ()):
        rows.append(
            (
                f"+ {e['effect']}",
                e["gap_after"],
                *[e["per_record_gap"].get(r) for r in records],
                e.get("place") or "",
                e.get("shape") or "",
            )
        )
    rows.append(("noise floor", b["noise_floor"], *[None] * len(records), "", ""))
    return heads, rows


def ladder_figure(doc: dict):
    import plotly.graph_objects as go

    b, v = doc["baseline"], doc["verdict"]
    names = ["baseline"] + [f"+ {e['effect']}" for e in v.get("effects", ())]
    gaps = [b["holdout_gap"]] + [e["gap_after"] for e in v.get("effects", ())]
    fig = go.Figure(
        go.Bar(
            x=names,
            y=gaps,
            name="holdout gap",
            marker_color=COLORS[0],
            hovertemplate="%{x}<br>holdout gap %{y:.4g}<extra></extra>",
        )
    )
    fig.add_trace(
        go.Scatter(
            x=names,
            y=[b["noise_floor"]] * len(names),
            mode="lines",
            name="noise floor",
            line=dict(color="red", dash="dash"),
        )
    )
    fig.update_layout(
        template=TEMPLATE,
        height=380,
        title=f"Ladder: holdout gap ({doc.get('gap_metric')}) after each rung",
        yaxis_title=f"holdout gap {doc.get('gap_metric')} [-]",
    )
    return fig


def restoring_force_figures(doc: dict):
    """One figure per fitted curve of the verdict's rungs: total force of the place and the baseline's."""
    import plotly.graph_objects as go

    from ..effects.shapes.reading import BASELINE_REFERENCE

    figures = []
    for e in doc["verdict"].get("effects", ()):
        reading = e.get("reading") or {}
        for curve in reading.get("curves", ()):
            x = none_to_nan(curve["x"])
            fig = go.Figure()
            fig.add_trace(
                go.Scatter(
                    x=x, y=none_to_nan(curve["force"]), name=f"fitted ({e['effect']})", line=dict(color=COLORS[1])
                )
            )
            fig.add_trace(
                go.Scatter(
                    x=x,
                    y=none_to_nan(curve["baseline"]),
                    name=curve.get("reference", BASELINE_REFERENCE),
                    line=dict(color="#333", dash="dash"),
                )
            )
            fig.update_layout(
                template=TEMPLATE,
                height=380,
                title=f"{(e.get('place') or '').replace('_', ' ')}: {(e.get('shape') or '').replace('_', ' ')}"
                f" — force against {curve['against']}",
                xaxis_title=f"{curve['against']} [{curve['x_unit']}]",
                yaxis_title=f"force [{curve.get('force_unit', 'N')}]",
            )
            figures.append(fig)
    return figures


def diagnose_page(doc: dict) -> str:
    v, b = doc["verdict"], doc["baseline"]
    places = "; ".join(
        f"{e['place'].replace('_', ' ')}: {e['shape'].replace('_', ' ')}"
        for e in v.get("effects", ())
        if e.get("place") and e.get("shape")
    )
    if v.get("effect") in ("unexplained", "none"):
        # the ladder climbed is still reported, but it is not the verdict: an 'unexplained' page read
        # "Verdict: 'payload_compliance', read by shape: cushion: hardening" above its own summary's "no
        # candidate explains the gap"
        climbed = " + ".join(e["effect"] for e in v.get("effects", ()))
        head = f"Verdict: {v['effect']!r}" + (
            f" (the ladder climbed, not a finding: {climbed}; {places})" if climbed else ""
        )
    else:
        names = " + ".join(e["effect"] for e in v.get("effects", ())) or v.get("effect")
        head = f"Verdict: {names!r}" + (
            f" (confidence {v['confidence']:.2f})" if v.get("confidence") is not None else ""
        )
        head += f", read by shape: {places}" if places else ""
    verdict = [
        head + ".",
        v.get("summary", ""),
        f"Where: {doc.get('where', {}).get('summary', '')}",
        f"Baseline holdout gap {b['holdout_gap']:.3g} ({doc.get('gap_metric')}), noise floor {b['noise_floor']:.3g}.",
    ]
    sentences = [(e.get("reading") or {}).get("sentence") for e in v.get("effects", ())]
    cand_heads = (
        "candidate",
        "holdout gap [-]",
        "train gap [-]",
        "shrink [%]",
        "excess shrink [%]",
        "qualifies",
        "extra parameters",
    )
    cand_rows = [
        (
            c["effect"],
            c["holdout_gap"],
            c["train_gap"],
            c["shrink_pct"],
            c["excess_shrink_pct"],
            c["qualifies"],
            c["n_params"],
        )
        for c in doc.get("candidates", ())
    ]
    sections = [Section("Ladder", tables=[table(*ladder_rows(doc))], figures=[ladder_figure(doc)])]
    pictures = restoring_force_figures(doc)
    if pictures or any(sentences):
        sections.append(
            Section("Restoring force: the fitted shapes", sentences=[s for s in sentences if s], figures=pictures)
        )
    sections.append(Section("Candidates (best first)", tables=[table(cand_heads, cand_rows)]))
    return page(
        f"diagnose: {doc.get('model')}",
        [t for t in verdict if t],
        sections,
        meta=f"{doc.get('time_s', float('nan')):.1f} s",
    )
