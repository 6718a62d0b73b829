"""``meshlab-vis``: the command line.

:data:`COMMANDS` maps each command to its module under :mod:`meshlab_vis.commands`
(``add_arguments(parser)`` + ``run(args) -> int``); only the module of the command that
runs is imported. Errors the library raises on purpose
(:class:`~meshlab_vis.errors.MeshlabVisError`) are printed as one line and exit non-zero;
nothing else is printed as a traceback unless ``MESHLAB_VIS_DEBUG=1``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings

from meshlab_vis.errors import MeshlabVisError

#: command -> (module, one-line help)
COMMANDS = {
    "info": ("meshlab_vis.commands.info", "validate a mesh file and print its statistics"),
    "demo": ("meshlab_vis.commands.demo", "high-res vs 500 triangles vs 500 triangles + normal map, side by side"),
    "atlas": ("meshlab_vis.commands.atlas", "texture atlas of a mesh (LSCM, harmonic, SLIM) with distortion analysis"),
    "bake": ("meshlab_vis.commands.bake", "bake normal, height, AO and light maps from HIGH onto LOW"),
    "shadows": ("meshlab_vis.commands.shadows",
                "shadow maps, PCF, PCSS, area lights and shadow volumes vs ray-traced references"),
    "view": ("meshlab_vis.commands.view", "desktop viewer: original vs LOD vs LOD + maps, every knob live"),
    "gallery": ("meshlab_vis.commands.gallery",
                "GLSL surface-detail materials (normal, bump, displacement, parallax, relief, specular, alpha, "
                "light maps)"),
    "batch": ("meshlab_vis.commands.batch",
              "parameter sweeps (meshes x faces x map sizes x samples) on Dask, resumable, with a report"),
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only ``command``'s module is imported, to declare its options."""
    parser = argparse.ArgumentParser(
        prog="meshlab-vis",
        description="Real-time surface detail and shadows: LODs with baked maps, measured against references.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == command:
            mod = importlib.import_module(module)
            mod.add_arguments(p)
            p.set_defaults(func=mod.run)
    return parser


def _command_of(argv: list[str]) -> str | None:
    """The command named in ``argv``: its first word that is not an option (the top level
    has no options that take a value)."""
    word = next((a for a in argv if not a.startswith("-")), None)
    return word if word in COMMANDS else None


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings (e.g. a reader's missing texture) as one ``warning:`` line, no source line."""
    print(f"warning: {message}", file=sys.stderr if file is None else file)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    warnings.showwarning = _show_warning
    args = build_parser(_command_of(argv)).parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except MeshlabVisError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output (e.g. `| head`) has gone: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except MemoryError:
        print("error: out of memory; lower --res, --samples or --size", file=sys.stderr)
        return 3
    except Exception as exc:  # a bug: one line, the traceback only on request
        if os.environ.get("MESHLAB_VIS_DEBUG"):
            raise
        print(f"internal error: {type(exc).__name__}: {exc} (set MESHLAB_VIS_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
