"""The hook specifications, the plug-in manager and tourguide's default plug-ins.

Plug-in authors import ``hookimpl`` from here::

    from tourguide.plugins import hookimpl

    class MyTracker:
        @hookimpl
        def tourguide_tracking_update(self, frame): ...
"""

from .manager import DEFAULT_PLUGINS, hookimpl, make_plugin_manager

__all__ = ["hookimpl", "make_plugin_manager", "DEFAULT_PLUGINS"]
