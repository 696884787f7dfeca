"""Stage events become spoken notices in the dialog (``DialogManager.handle_event``)."""

from __future__ import annotations

from tourguide.config import default_config
from tourguide.dialog import replies
from tourguide.dialog.manager import DialogManager
from tourguide.robot.messages import Event, EventKind


class NoHook:
    def tourguide_questions_select(self, time, pose):
        return None


def make_dialog():
    said: list[str] = []
    dialog = DialogManager(NoHook(), lambda text: said.append(text) or 0.0, default_config())
    return dialog, said


def test_a_hidden_guide_is_asked_to_stay_in_view_on_the_tour_only():
    dialog, said = make_dialog()
    assert dialog.mode == "tour" and dialog.now == 0.0
    dialog.handle_event(Event(0.0, EventKind.GUIDE_HIDDEN, "Please stay in view"))
    assert said == [replies.STAY_IN_VIEW]
    dialog.now = 4.0  # within hidden_notice_interval_s (5 s) of the last one: not repeated
    dialog.handle_event(Event(4.0, EventKind.GUIDE_HIDDEN))
    assert said == [replies.STAY_IN_VIEW]
    dialog.now = 7.0
    dialog.handle_event(Event(7.0, EventKind.GUIDE_HIDDEN))
    assert said == [replies.STAY_IN_VIEW] * 2
    dialog.now = 8.0  # other notices keep notice_interval_s (20 s)
    dialog.handle_event(Event(8.0, EventKind.GUIDE_TOO_FAR))
    dialog.now = 20.0
    dialog.handle_event(Event(20.0, EventKind.GUIDE_TOO_FAR))
    assert said == [replies.STAY_IN_VIEW] * 2 + [replies.SLOW_DOWN]
    dialog.mode = "navigation"
    dialog.now = 60.0
    dialog.handle_event(Event(60.0, EventKind.GUIDE_HIDDEN))
    assert said[-1] == replies.SLOW_DOWN
