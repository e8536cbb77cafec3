"""A command-line argument holding a JSON object, for the benchmark scripts' override flags."""

from __future__ import annotations

import argparse
import json
from typing import Any


def json_object(parser: argparse.ArgumentParser, flag: str, text: str, what: str) -> dict[str, Any]:
    """``text`` parsed as a JSON object, or ``parser.error`` naming ``flag`` and ``what`` it holds.

    ``what`` ends the message "... is not a JSON object of <what>", e.g. "tracker fields".
    """
    try:
        value = json.loads(text)
    except json.JSONDecodeError:
        value = None
    if not isinstance(value, dict):
        parser.error(f"{flag}: {text!r} is not a JSON object of {what}")
    return value
