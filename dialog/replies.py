"""The chair's spoken replies, in one place so wording stays consistent and testable.

Each function returns the sentence to say; the dialog manager never builds replies inline.
"""

from __future__ import annotations

PERSPECTIVE_WORDS = {"guide": "you are", "both": "we are", "robot": "I am"}
POSITION_WORDS = {
    "at": "in",
    "entering": "entering",
    "facing": "facing",
    "approaching": "approaching",
    "near": "near",
}


#: Possessives of common nouns take "the" ("the nurse's station"); others are names.
COMMON_POSSESSIVES = {
    "nurse's",
    "nurses'",
    "men's",
    "women's",
    "children's",
    "visitor's",
    "visitors'",
    "staff's",
    "resident's",
    "residents'",
    "doctor's",
    "director's",
    "manager's",
    "student's",
    "students'",
    "teacher's",
    "employee's",
    "employees'",
    "guest's",
    "guests'",
    "ladies'",
}


def article(label: str) -> str:
    """'the kitchen' and "the nurse's station", but "John's room" stays without an article."""
    words = label.split()
    if not words:
        return label
    first = words[0].lower()
    if first in ("my", "our", "the", "your", "his", "her", "their"):
        return label
    if ("'" in first) and first not in COMMON_POSSESSIVES:
        return label
    return f"the {label}"


def tag_phrase(label: str, kind: str, view: str, pos: str) -> str:
    """'we are in the kitchen', as the guide said it (for confirmation)."""
    subject = {"guide": "you are", "both": "we are", "robot": "I am"}.get(view, "we are")
    if kind == "object":
        where = {"facing": "facing", "approaching": "approaching"}.get(
            pos, "near" if pos == "near" else "at"
        )
    else:
        where = POSITION_WORDS.get(pos, "in")
    return f"{subject} {where} {article(label)}"


def confirm_tag(label: str, kind: str, view: str, pos: str) -> str:
    return f"Did you say {tag_phrase(label, kind, view, pos)}?"


def tag_recorded(label: str, kind: str) -> str:
    noun = "place" if kind == "place" else "object"
    return f"Okay, I have recorded the {noun} {label}."


def confirm_description(figure: str, relation: str, landmark: str) -> str:
    return f"Did you say {describe_phrase(figure, relation, landmark)}?"


RELATION_WORDS = {
    "near": "near",
    "away": "away from",
    "front": "in front of",
    "behind": "behind",
    "left": "to the left of",
    "right": "to the right of",
    "down": "down",
    "across": "across from",
    "next_to": "next to",
    "past": "past",
}


def describe_phrase(figure: str, relation: str, landmark: str) -> str:
    rel = RELATION_WORDS.get(relation, relation.replace("_", " "))
    if landmark == "robot":
        lm = "me"
    elif landmark == "guide":
        lm = "you"
    else:
        lm = article(landmark)
    return f"{article(figure)} is {rel} {lm}"


SORRY = "Sorry, I didn't understand."
SAY_AGAIN = "Sorry. Please say it again."
REASK_PLACE = "Sorry. Where are we? Please say it again."
REASK_OBJECT = "Sorry. What is here? Please say it again."
I_SEE_YOU = "I see you."
STAND_IN_FRONT = "I can't see you. Please stand in front of me and say: I am in front of you."
YES_I_SEE_YOU = "Yes, I see you."
NO_I_DONT_SEE_YOU = "No, I can't see you."
FOLLOWING = "Okay, I'm following you."
STOPPED = "Okay, I've stopped."
STOP_LISTENING = "Okay, I'll stop listening. Say 'resume listening' when you need me."
RESUMED = "I'm listening again."
CONFIRM_END_TOUR = "Are we done with the tour?"
CONTINUE_TOUR = "Okay, let's continue the tour."
NOTHING_PENDING = "Sorry, I didn't ask anything."
THANK_YOU = "Thank you."
NEVER_MIND = "Okay, never mind."
GUIDE_LOST = "I lost you. Please come back and stand in front of me."
SLOW_DOWN = "Please slow down."
STAY_IN_VIEW = "Please stay in view."
NO_PATH = "I can't find a way to you."
COLLISION_STOP = "I stopped to avoid a collision."
SCAN_TIMEOUT = "My laser scanners stopped. I'm stopping."
STILL_ON_TOUR = "We are still on the tour. Say 'we are done with the tour' first."
NO_NAVIGATION = "I can't drive there: no navigation plug-in is loaded."


def did_you_say(text: str) -> str:
    return f"Did you say: {text}?"


def on_floor(floor: str) -> str:
    return f"Okay, we are on floor {floor}."


def going_to(label: str) -> str:
    return f"Going to {article(label)}?"


def on_my_way(label: str) -> str:
    return f"Okay, going to {article(label)}."


def arrived(label: str) -> str:
    return f"We are in {article(label)}."


def unknown_place(label: str) -> str:
    return f"I don't know where {article(label)} is."


def no_way(label: str, reason: str = "") -> str:
    if reason:
        return f"I can't go to {article(label)}: {reason.rstrip('.')}."
    return f"I can't find a way to {article(label)}."


def which_one(label: str, options: list[str]) -> str:
    return f"Which {label} do you mean: " + " or ".join(options) + "?"


def where_we_are(label: str | None) -> str:
    return f"We are in {article(label)}." if label else "I don't know where we are."


def tour_finished(places: int, objects: int) -> str:
    return (
        f"The tour is finished. I learned {places} place{'s' if places != 1 else ''} and "
        f"{objects} object{'s' if objects != 1 else ''}. I am now in navigation mode."
    )


def tour_finish_failed(reason: str) -> str:
    return f"I could not finish the map: {reason}. Everything you told me is saved."


def described(figure: str) -> str:
    return f"Okay, I will remember where {article(figure)} is."
