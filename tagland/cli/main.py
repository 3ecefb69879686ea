"""`tagland` entry point: one Typer app; every bad input becomes one line and exit status 2."""

from __future__ import annotations

import importlib
import signal
import sys
import threading


def _exit_quietly(signum, frame) -> None:
    raise SystemExit(128 + signum)  # still importing: nothing has started, nothing to clean up


# A signal while the command's modules load (a second or more on a busy machine) ends it quietly,
# not with a traceback; main() installs the handlers for the run itself.
_LOADING = {}
if threading.current_thread() is threading.main_thread():
    for _sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(_sig) in (signal.SIG_DFL, signal.default_int_handler):
            _LOADING[_sig] = signal.signal(_sig, _exit_quietly)

import typer  # noqa: E402

try:  # typer >= 0.20 vendors click as typer._click; older typer uses click itself
    from typer._click.exceptions import ClickException, NoArgsIsHelpError
except ImportError:  # pragma: no cover
    from click.exceptions import ClickException, NoArgsIsHelpError

from tagland import __version__
from tagland.errors import UserError

# Each module registers its own commands with `register(app)`; heavy imports stay inside the
# command functions so that `tagland --help` and bad-flag errors are instant.
COMMAND_MODULES = [
    "tagland.cli.sim",
    "tagland.cli.grid",
    "tagland.cli.info",
    "tagland.cli.batch",
    "tagland.cli.detect",
    "tagland.cli.board",
    "tagland.cli.calibrate",
    "tagland.cli.bench",
    "tagland.cli.fly",
]

app = typer.Typer(
    name="tagland",
    help="Land a multirotor on a moving platform with a downward camera and AprilTags.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"tagland {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
) -> None:
    """Land a multirotor on a moving platform with a downward camera and AprilTags."""


for _name in COMMAND_MODULES:
    importlib.import_module(_name).register(app)
for _sig, _handler in _LOADING.items():
    signal.signal(_sig, _handler)


MAX_ERROR_CHARS = 300  # an error line names the input and the problem; it never echoes a whole file


def fail(message: str) -> None:
    """Print `tagland: error: message` on one line (at most MAX_ERROR_CHARS) to stderr."""
    text = " ".join(str(message).split())
    if len(text) > MAX_ERROR_CHARS:
        text = text[: MAX_ERROR_CHARS - 3] + "..."
    print(f"tagland: error: {text}", file=sys.stderr)


def _stop_like_ctrl_c(signum, frame) -> None:
    """SIGTERM and SIGHUP stop a command as Ctrl-C does, so its clean-up runs (staged outputs
    removed, a flight left in HOLD, a batch's trials kept) instead of the process just dying."""
    handler = signal.getsignal(signal.SIGINT)
    if callable(handler) and handler is not _stop_like_ctrl_c:
        handler(signal.SIGINT, frame)  # Python's (KeyboardInterrupt) or asyncio's (cancels the flight)
    else:  # SIGINT ignored (a background job): still stop
        raise KeyboardInterrupt


def _install_signal_handlers() -> dict:
    """Our handlers for SIGTERM/SIGHUP where they are at their default; returns what to restore."""
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, signal.SIGHUP):
            if signal.getsignal(sig) in (signal.SIG_DFL, None):
                previous[sig] = signal.signal(sig, _stop_like_ctrl_c)
    return previous


def main(argv: list[str] | None = None) -> int:
    previous = _install_signal_handlers()
    try:
        return _main(argv)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _main(argv: list[str] | None) -> int:
    try:
        command = typer.main.get_command(app)
        rv = command.main(args=argv, prog_name="tagland", standalone_mode=False)
    except UserError as exc:
        fail(str(exc))
        return 2
    except OSError as exc:  # the machine refused (a full disk, a file system gone read-only): one line
        where = f"{exc.filename}: " if exc.filename else ""
        fail(f"{where}{exc.strerror or exc}")
        return 2
    except NoArgsIsHelpError as exc:
        print(exc.ctx.get_help() if exc.ctx else "", file=sys.stderr)
        return 2
    except ClickException as exc:
        fail(exc.format_message())
        return 2
    except typer.Exit as exc:
        return exc.exit_code
    except (typer.Abort, KeyboardInterrupt):
        fail("interrupted")
        return 130
    return rv if isinstance(rv, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
