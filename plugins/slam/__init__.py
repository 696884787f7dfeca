"""The default SLAM stage: online pose-graph SLAM with gtsam ISAM2 (see ``plugin``).

``make_plugin(config)`` is the factory registered as "tourguide.slam" in DEFAULT_PLUGINS.
"""

from .plugin import Node, SlamConfig, SlamPlugin, make_plugin

__all__ = ["SlamPlugin", "SlamConfig", "Node", "make_plugin"]
