"""Study pages in a real browser: id, instructions, task question, Likert, closing."""

from __future__ import annotations

from browser_helpers import wait_page


def _radio(page, item: int, value_index: int):
    return page.locator(f'input[name="ase-q{item}"][value="{value_index}"]')


def test_pid_typed_in_then_instructions_and_closing(server, open_tab, pool):
    page = open_tab("")
    wait_page(page, "pid")
    page.fill("#ase-pid", "bad id!")
    page.press("#ase-pid", "Enter")
    page.wait_for_selector(".ase-err")
    page.fill("#ase-pid", "typed-7")
    page.press("#ase-pid", "Enter")  # Enter in the id field submits; it is no task key
    p = server.wait_for_participant("typed-7")
    fut = pool.submit(p.show_instructions, "Find the goal.\n\nUse the keys W, A, S, D.", title="How it works")
    wait_page(page, "instructions")
    assert "Use the keys W, A, S, D." in page.locator(".ase-card").inner_text()
    assert not fut.done()
    page.click("#ase-continue")
    assert fut.result(timeout=10) is None
    # the typed id went into the URL, so a reload comes back as the same participant
    page.wait_for_function("location.search.startsWith('?pid=typed-7&k=')")  # with the session's secret
    p.show_closing("All done. Thank you!")
    wait_page(page, "closing")
    assert "All done" in page.locator(".ase-card").inner_text()


def test_task_question_needs_an_answer_and_a_confirmation(server, open_tab, pool):
    page = open_tab("?pid=q1")
    p = server.wait_for_participant("q1")
    p.confirm_task = True  # the protocol's confirm: {task: true}
    question = {
        "prompt": "Which goal were you sent to?",
        "options": [(3, "the north-east corner"), (7, "the centre"), (9, "the west door")],
    }
    fut = pool.submit(p.answer_task, question)
    wait_page(page, "answer_task")
    page.click("#ase-submit")  # nothing chosen: refused, not skipped
    page.wait_for_selector("#ase-error")
    assert not fut.done()
    page.get_by_text("the centre").click()
    page.click("#ase-submit")
    wait_page(page, "answer_task_confirm")
    assert "the centre" in page.locator(".ase-summary").inner_text()
    page.click("#ase-confirm")
    assert fut.result(timeout=10) == 7


def test_likert_questionnaire_requires_every_item_and_confirms(server, open_tab, pool, artifacts):
    page = open_tab("?pid=q2")
    p = server.wait_for_participant("q2")
    items = ["The assistant helped me.", "I trusted what I saw.", "The task was hard."]
    fut = pool.submit(p.answer_questionnaire, "About this block", items)
    wait_page(page, "answer_questionnaire")
    assert page.locator("table.ase-likert tbody tr").count() == 3
    assert page.locator('input[name="ase-q0"]').count() == 7
    _radio(page, 0, 4).check()
    _radio(page, 2, 0).check()
    page.click("#ase-submit")
    page.wait_for_selector("#ase-error")
    assert page.locator("tr.ase-missing").get_attribute("data-item") == "1"
    assert _radio(page, 0, 4).is_checked()  # what was answered is kept
    page.screenshot(path=str(artifacts / "questionnaire.png"))
    _radio(page, 1, 6).check()
    page.click("#ase-submit")
    wait_page(page, "answer_questionnaire_confirm")
    page.click("#ase-back")  # change of mind: back to the form, answers still there
    wait_page(page, "answer_questionnaire")
    assert _radio(page, 1, 6).is_checked()
    _radio(page, 1, 5).check()
    page.click("#ase-submit")
    wait_page(page, "answer_questionnaire_confirm")
    assert not fut.done()
    page.screenshot(path=str(artifacts / "questionnaire_confirm.png"))
    page.click("#ase-confirm")
    assert fut.result(timeout=10) == [5, 6, 1]
