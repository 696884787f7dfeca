"""Grammar sources and word lists: one source of truth for the recognizers and the parser."""
