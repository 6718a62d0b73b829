"""The desktop viewer: side-by-side original, LOD and LOD with maps, every knob live.

Qt is imported only by the modules that need it (``window``, ``views``, ``panels``,
``worker``); ``techniques`` and ``stages`` work without a display.
"""
