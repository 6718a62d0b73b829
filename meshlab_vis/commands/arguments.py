"""Argument types the commands share."""

from __future__ import annotations

import argparse


def positive_int(text: str) -> int:
    """argparse type: a whole number above zero."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {value}")
    return value


def add_up_argument(parser: argparse.ArgumentParser) -> None:
    """``--up x|y|z``: the input's up axis for its views (default: detected, see
    :mod:`meshlab_vis.geometry.up_axis`)."""
    parser.add_argument("--up", choices=("x", "y", "z"), default=None,
                        help="the model's up axis (default: from the file's conventions, else from its shape)")
