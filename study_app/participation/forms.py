"""Pages that wait for the participant's answer, on a `TabController`: a button to go on,
consent, and forms where every item needs an answer (a task question, a Likert
questionnaire), with an optional "check your answers" step."""

from __future__ import annotations

from study_app.participation.tab import TabController
from study_app.web import pages


def continue_page(tab: TabController, text: str, *, title: str, button: str, page_id: str) -> None:
    """A text and one button; until it is clicked (or Enter pressed: it has the focus)."""
    with tab.cv:
        rid = tab.new_rid("i")
        shown_at = tab.show(page_id, lambda: pages.instructions_body(rid, title, text, button))
        tab.await_ui({rid}, "show_instructions", shown_at)


def consent(tab: TabController, text: str, *, title: str, agree: str, decline: str) -> bool:
    """True when the participant agrees; False after they decline and confirm it (a "go
    back" returns to the consent page)."""
    with tab.cv:
        while True:
            rid = tab.new_rid("consent")
            shown_at = tab.show("consent", lambda rid=rid: pages.consent_body(rid, title, text, agree, decline))
            ev = tab.await_ui({rid}, "ask_consent", shown_at)
            if ev.data.get("a") == "agree":
                return True
            if ev.data.get("a") != "decline":
                continue
            rid2 = tab.new_rid("decline")
            shown_at = tab.show("consent_confirm", lambda rid2=rid2: pages.decline_body(rid2))
            ev = tab.await_ui({rid2}, "ask_consent", shown_at)
            if ev.data.get("a") == "confirm":
                return False


def submitted(raw: object, n: int, k: int) -> list[int | None] | None:
    """The answers of a submitted form of ``n`` items with ``k`` options each: one option
    index (an int, never a bool: ``True`` is not option 1) or None (unanswered) per item.
    None when ``raw`` is not what the page sends (not a list, another length, a bool, a
    float, a string, an index out of range): a crafted message is refused whole."""
    if not isinstance(raw, list) or len(raw) != n:
        return None
    if not all(v is None or (type(v) is int and 0 <= v < k) for v in raw):
        return None
    return list(raw)


def form(
    tab: TabController,
    during: str,
    title: str,
    intro: str,
    items: list[str],
    options: list[str],
    *,
    kind: str,
    anchors: tuple[str, str] | None = None,
    confirm: bool = True,
) -> list[int]:
    """Run a form until every item has an answer (and, with ``confirm``, the participant
    confirms); the option index of each item. What was answered survives a refusal."""
    n, k = len(items), len(options)
    values: list[int | None] = [None] * n
    missing: list[int] = []
    with tab.cv:
        while True:
            rid = tab.new_rid("f")
            vals, miss = list(values), list(missing)
            shown_at = tab.show(
                during,
                lambda rid=rid, vals=vals, miss=miss: pages.form_body(
                    rid, title, intro, items, options, vals, miss, kind=kind, anchors=anchors
                ),
            )
            ev = tab.await_ui({rid}, during, shown_at)
            if ev.data.get("a") != "submit":
                continue
            answers = submitted(ev.data.get("v"), n, k)
            if answers is None:  # not what the page sends: shown again as it was, nothing taken
                continue
            values = answers
            missing = [i for i, v in enumerate(values) if v is None]
            if missing:
                continue
            if confirm:
                rid2 = tab.new_rid("c")
                rows = [
                    (
                        items[i],
                        options[v]
                        + (f" ({anchors[0]})" if anchors and v == 0 else "")
                        + (f" ({anchors[1]})" if anchors and v == k - 1 else ""),
                    )
                    for i, v in enumerate(values)
                ]
                shown_at = tab.show(during + "_confirm", lambda rid2=rid2, rows=rows: pages.confirm_body(rid2, title, rows))
                ev = tab.await_ui({rid2}, during, shown_at)
                if ev.data.get("a") != "confirm":
                    continue
            # what follows may take a moment (the next episode, or a refit of the user model)
            tab.show(
                "saved", lambda: pages.message_body("Thank you", "Your answers were saved. The next part is being prepared.", busy=True)
            )
            return [int(v) for v in values]
