"""Every command's front door: one line for a refusal (exit 2), one line for a bug (exit 1, the
traceback saved to a file), for `ontogeny` and for the `python -m ontogeny.*` side tools alike.

    sys.exit(front_door.guarded("python -m ontogeny.recovery.reflex_build", lambda: main(argv)))

A refusal is a ValueError (the project's errors: file, key and what was expected) or an OSError
(the file system refused a path the user gave); argparse's through Parser, on one line too.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path

from ontogeny import __version__

# What a file-system refusal means for the path the user gave.
OS_EXPECTED = {
    FileExistsError: "is a file where a folder should be made (expected a folder or a new path)",
    NotADirectoryError: "a part of this path is a file (expected folders)",
    IsADirectoryError: "is a folder (expected a file)",
    PermissionError: "permission denied (expected a path this user may write)",
    FileNotFoundError: "not found (expected a file or folder that exists)",
    UnicodeDecodeError: "not UTF-8 text",
}


class Parser(argparse.ArgumentParser):
    """argparse with its refusals on one line, like every other refusal (exit status 2)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def crash_report(command: str, exc: BaseException) -> Path | None:
    """Save the full traceback of an unexpected exception; the path, or None if nowhere is writable."""
    text = (f"ontogeny {__version__}, command: {' '.join([Path(sys.argv[0]).name, *sys.argv[1:]])}\n"
            f"python {sys.version.split()[0]} on {sys.platform}\n\n"
            + "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)))
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "ontogeny" / "crashes"
    name = f"{command.replace(' ', '-').replace('/', '_')}-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.txt"
    for folder in (cache, Path(tempfile.gettempdir())):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / name
            path.write_text(text)
            return path
        except OSError:
            continue
    return None


def one_line(exc: BaseException) -> str:
    """The exception's message on one line (a compiler's output stays readable but unbroken)."""
    text = str(exc).strip() or type(exc).__name__
    first, _, rest = text.partition("\n")
    return first if not rest.strip() else f"{first} [{len(rest.splitlines())} more lines with --debug]"


def guarded(prog: str, run, debug: bool = False, refusals: tuple = (), command: str | None = None) -> int:
    """run() under the front door's rules; its exit status. prog starts every line printed."""
    try:
        return run()
    except (ValueError, *refusals) as exc:  # validation errors carry file, key and expectation
        if debug:
            raise
        if isinstance(exc, UnicodeDecodeError):
            print(f"{prog}: {OS_EXPECTED[UnicodeDecodeError]} ({exc.reason} at byte {exc.start})", file=sys.stderr)
        else:
            print(f"{prog}: {one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:  # the file system refused: a path the user gave, a full disk
        if debug:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        reason = next((text for kind, text in OS_EXPECTED.items() if isinstance(exc, kind)), exc.strerror or str(exc))
        print(f"{prog}: {where}{reason}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - anything else is a bug: say so in one line
        if debug:
            raise
        saved = crash_report(command or prog, exc)
        where = f"the full traceback is in {saved}" if saved else "no file could be written for the traceback"
        print(f"{prog}: internal error (a bug in Ontogeny, please report it): "
              f"{type(exc).__name__}: {one_line(exc)}; {where}; --debug shows it", file=sys.stderr)
        return 1
