"""Typed errors. Every message says what is wrong and what to do about it.

The CLI prints ``str(error)`` and exits with ``error.exit_code``; no traceback.
"""


class MeshlabVisError(Exception):
    """Base class of every error the library raises on purpose."""

    exit_code = 2


class MeshError(MeshlabVisError):
    """A mesh file or mesh array is unreadable, malformed or unsuitable."""


class OptionError(MeshlabVisError):
    """An option value is out of range or inconsistent with another."""


class BakeError(MeshlabVisError):
    """Baking cannot produce a meaningful map (e.g. the meshes do not overlap)."""


class RenderError(MeshlabVisError):
    """The renderer failed (shader compile error, no OpenGL context)."""


class OutputError(MeshlabVisError):
    """An output location cannot be written (or would overwrite an input)."""


class MeshWarning(UserWarning):
    """A reader loaded the file but left something out (e.g. a missing texture file); the
    message names it. The CLI prints it as one ``warning:`` line."""
