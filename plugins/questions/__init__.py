"""Question asking (seed 000 §V.A): QMDP selection over the grounding plug-in's particles
(``qmdp``) and the plug-in that implements ``tourguide_questions_select`` and
``tourguide_questions_answer`` (``plugin``). docs/grounding.md describes it."""

from __future__ import annotations

from .plugin import QuestionsPlugin, make_plugin

__all__ = ["QuestionsPlugin", "make_plugin"]
