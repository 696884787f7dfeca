"""tourguide.dialog.commands."""
