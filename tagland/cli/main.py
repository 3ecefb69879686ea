"""`tagland` entry point: one Typer app; every bad input becomes one line and exit status 2."""

from __future__ import annotations

import importlib
import sys

from tagland import stop_signals

# A stop while the command's modules load (a second or more on a busy machine) ends it quietly,
# never inside an import (see stop_signals); main() takes the signals again for the run itself.
_LOADING = stop_signals.install(stop_signals.Phase.LOADING)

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
if (_held := stop_signals.restore(_LOADING)) is not None:
    raise SystemExit(128 + _held)  # a stop that came while loading: nothing has started


MAX_ERROR_CHARS = 300  # an error line names the input and the problem; it never echoes a whole file


def fail(message: str) -> None:
    """Print `tagland: error: message` on one line (at most MAX_ERROR_CHARS) to stderr."""
    text = " ".join(str(message).split())
    if len(text) > MAX_ERROR_CHARS:
        text = text[: MAX_ERROR_CHARS - 3] + "..."
    print(f"tagland: error: {text}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """SIGINT, SIGTERM and SIGHUP stop the command as Ctrl-C does, so its clean-up runs (staged
    outputs removed, a flight left in HOLD, a batch's trials kept); one that arrives after the
    command's try has ended still ends the process with 128 + its number."""
    previous = stop_signals.install(stop_signals.Phase.BETWEEN)
    rc = 130
    try:
        rc = _main(argv)
    finally:
        held = stop_signals.restore(previous)
    return rc if held is None else 128 + held


def _main(argv: list[str] | None) -> int:
    try:
        command = typer.main.get_command(app)
        with stop_signals.armed():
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
