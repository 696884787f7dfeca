"""Grammar sources and word lists: one source of truth for the recognizers and the parser.

``load_grammar("tour")`` / ``load_grammar("navigation")`` compile ``grammars/<mode>.yaml``
(hassil template format, see docs/grammar.md) into a parser (``Grammar.parse``), a JSGF grammar
for pocketsphinx (``Grammar.to_jsgf``) and a phrase list for vosk (``Grammar.phrases``).
"""

from .grammar import MODES, Grammar, Parse, load_grammar, out_of_dictionary
from .source import GrammarError

__all__ = ["MODES", "Grammar", "GrammarError", "Parse", "load_grammar", "out_of_dictionary"]
