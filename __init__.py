"""tourguide: a voice-commandable wheelchair that learns a building from a narrated guided tour.

The repository root is this package; its subpackages are the design card's folders:

- ``tourguide.dialog``   dialog manager, speech front end, console, transcripts, CLI
- ``tourguide.grammars`` grammar sources and word lists (one source of truth for ASR and NLU)
- ``tourguide.plugins``  hook specifications, the plug-in manager and the default plug-ins
- ``tourguide.robot``    message types, the RobotBody interface, map files, log replay
- ``tourguide.sim``      the simulator body, worlds, people, scenarios and metrics
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("tourguide")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+source"
