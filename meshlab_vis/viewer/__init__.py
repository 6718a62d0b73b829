"""The desktop viewer: side-by-side original, LOD and LOD with maps, every knob live.

``controller`` holds the viewer's state and actions (the model, the LOD, the caches, the
jobs, export and report) with Qt's core module only, so it runs without a window;
``window``, ``panels``, ``views`` and ``maps`` are the widgets that drive it and show its
results; ``worker`` runs its jobs on a thread; ``techniques`` (the registries of materials
and shadow techniques) imports no Qt at all.
"""
