"""tourguide: a voice-commandable wheelchair that learns a building from a narrated guided tour.

The repository root is this package; its subpackages are the design card's folders:

- ``tourguide.dialog``   dialog manager, speech front end, console, transcripts, CLI
- ``tourguide.grammars`` grammar sources and word lists (one source of truth for ASR and NLU)
- ``tourguide.plugins``  hook specifications, the plug-in manager and the default plug-ins
- ``tourguide.robot``    message types, the RobotBody interface, map files, log replay
- ``tourguide.sim``      the simulator body, worlds, people, scenarios and metrics
"""

import os
from importlib.metadata import PackageNotFoundError, version

# The loop is single-threaded and its matrices are small (scan matching, filters, clustering of
# a few hundred points): a multi-threaded BLAS only adds hand-off overhead, which on a loaded
# 2-core machine made a 30x30 eigen-decomposition 80x slower (43 ms vs 0.5 ms). Default the BLAS
# pools to one thread unless the user set them; this works when tourguide is imported before
# numpy, and the Session enforces it with threadpoolctl otherwise.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

try:
    __version__ = version("tourguide")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+source"
