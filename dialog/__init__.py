"""The centre: dialog manager, speech front end, text console, transcripts, app wiring, CLI."""
