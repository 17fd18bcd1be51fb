"""What every fishbot command line shares: parsing into a config, and bad input as one sentence.

A command refuses bad input with one line on stderr, ``<prog>: error: <what was wrong and how to fix
it>``, and exit status 2 (as argparse does), before it creates any output. :func:`parse_config` turns
draccus's and YAML's parse errors (a traceback each) into such a sentence; :func:`run_main` turns the
:class:`ValueError` that fishbot's validators raise into one.
"""

from __future__ import annotations

import contextlib
import io
import sys
from collections.abc import Callable, Sequence
from typing import NoReturn

from fishbot.checks import UsageError, check_output_dir, check_positive, one_line

__all__ = [
    "USAGE_EXIT",
    "UsageError",
    "check_output_dir",
    "check_positive",
    "fail",
    "one_line",
    "parse_config",
    "run_main",
]

USAGE_EXIT = 2
"""Exit status of a refused input (argparse's)."""


def parse_config[T](cls: type[T], args: Sequence[str]) -> T:
    """``draccus.parse(cls, args=args)``, with every parse error raised as a :class:`UsageError`.

    ``--help`` still prints and exits 0. An unknown flag would otherwise print argparse's usage block
    and a type error a traceback; here each becomes its last line, the one that says what was wrong.

    Raises:
        UsageError: an unknown flag, a value of the wrong type, an unreadable config file.
    """
    import draccus
    import yaml
    from draccus.utils import DraccusException

    captured = io.StringIO()
    try:
        with contextlib.redirect_stderr(captured):
            return draccus.parse(cls, args=list(args))
    except SystemExit as e:
        if e.code in (0, None):
            sys.stderr.write(captured.getvalue())
            raise
        lines = [line for line in captured.getvalue().splitlines() if line.strip()]
        last = lines[-1] if lines else f"invalid arguments {list(args)}"
        raise UsageError(last.split("error: ", 1)[-1] + " (--help lists every flag)") from None
    except DraccusException as e:
        # draccus names the field as `a.b`: say it as the flag the user typed.
        text = one_line(e)
        if text.startswith("`") and "`:" in text:
            field, _, rest = text[1:].partition("`:")
            text = f"--{field}:{rest}"
        raise UsageError(f"{text} (--help lists every flag and its type)") from None
    except yaml.YAMLError as e:
        problem = getattr(e, "problem", None) or one_line(e)
        raise UsageError(
            f"a value or config file is not valid YAML ({problem}); check brackets and quotes"
        ) from None
    except (OSError, TypeError) as e:  # a config file that cannot be read, or a field of the wrong kind
        raise UsageError(one_line(e)) from None


def fail(prog: str, message: object) -> NoReturn:
    """Print ``<prog>: error: <message>`` as one line on stderr and exit with status 2."""
    print(f"{prog}: error: {one_line(message)}", file=sys.stderr)
    raise SystemExit(USAGE_EXIT)


def run_main(prog: str, fn: Callable[[], int | None]) -> int:
    """Run a command's body; a :class:`ValueError` (bad input) becomes :func:`fail`'s one line.

    Returns:
        ``fn``'s exit status (0 for None).
    """
    try:
        code = fn()
    except ValueError as e:
        fail(prog, e)
    return 0 if code is None else code
