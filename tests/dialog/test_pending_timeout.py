"""The dialog repeats an unanswered question once, then drops it (dialog.answer_timeout_s)."""

from __future__ import annotations

from tourguide.config import default_config
from tourguide.dialog.manager import DialogManager
from tourguide.dialog.replies import NEVER_MIND
from tourguide.robot.messages import Question, Utterance


class QuestionHook:
    """Stands in for the question plug-in: offers one question, records the answers."""

    def __init__(self) -> None:
        self.answers: list[str] = []
        self.offered = False

    def tourguide_questions_select(self, time, pose):
        if self.offered:
            return None
        self.offered = True
        return Question("Is the lounge behind me?", key="q1")

    def tourguide_questions_answer(self, question, answer, time):
        self.answers.append(answer)


def make_dialog(timeout: float = 10.0):
    config = default_config()
    config["dialog"]["answer_timeout_s"] = timeout
    hook = QuestionHook()
    said: list[tuple[float, str]] = []
    dialog: DialogManager

    def say(text: str) -> float:
        said.append((dialog.now, text))
        return dialog.now + 2.0  # every line takes 2 s to say

    dialog = DialogManager(hook, say, config)
    return dialog, hook, said


def test_unanswered_question_is_repeated_then_counted_invalid():
    dialog, hook, said = make_dialog()
    dialog.maybe_ask()
    assert [t for _, t in said] == ["Is the lounge behind me?"]
    dialog.check_pending(11.9)  # 9.9 s after the question ended: still waiting
    assert len(said) == 1
    dialog.check_pending(12.1)
    assert [t for _, t in said] == ["Is the lounge behind me?"] * 2
    dialog.check_pending(20.0)
    assert dialog.pending is not None and not hook.answers
    dialog.check_pending(24.2)  # 10.1 s after the repeat ended
    assert dialog.pending is None
    assert hook.answers == ["invalid"]
    assert dialog.is_free


def test_a_notice_after_the_question_restarts_the_wait_and_an_answer_still_lands():
    dialog, hook, said = make_dialog()
    dialog.maybe_ask()
    dialog.now = 3.0
    dialog.say("I stopped to avoid a collision.")  # ends at 5.0
    dialog.check_pending(14.0)
    assert len(said) == 2  # no repeat yet: 9 s after the notice ended
    dialog.now = 15.5
    dialog.hear(Utterance("yes", intent="answer", slots={"value": "yes"}, confidence=1.0))
    assert hook.answers == ["yes"]
    assert dialog.pending is None


def test_unanswered_confirmation_is_dropped_with_never_mind_and_zero_disables():
    dialog, _, said = make_dialog()
    dialog.hear(Utterance("we are done with the tour", intent="end_tour", slots={}, confidence=1.0))
    dialog.check_pending(12.5)
    dialog.check_pending(25.0)
    assert [t for _, t in said][-1] == NEVER_MIND
    assert dialog.pending is None

    dialog, _, said = make_dialog(timeout=0.0)
    dialog.hear(Utterance("we are done with the tour", intent="end_tour", slots={}, confidence=1.0))
    dialog.check_pending(1000.0)
    assert dialog.pending is not None and len(said) == 1
