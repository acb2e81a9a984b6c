"""The ``rbs`` command line. Each group of commands lives in its own module under
:mod:`pipelines.commands` and registers itself on :data:`app`.

Bad input exits with code 2 and one line on stderr (``error: ...``), never a traceback: usage errors
(a bad option value, an unknown option) with typer's message naming the option, the project's own
validation errors with theirs. Help text is plain (no rich markup), so bracketed units such as
``[r/min]`` and ``[default: ...]`` are shown as written.
"""

from __future__ import annotations

import signal
import sys

import typer

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,
    help="Rotor–ball-bearing vibration physics, datasets and surrogates.",
)

# Errors that are the user's: reported in one line, exit code 2.
USER_ERRORS: tuple[type[BaseException], ...] = (
    ValueError,
    KeyError,
    FileNotFoundError,
    NotADirectoryError,
    IsADirectoryError,
    PermissionError,
    FileExistsError,
    ConnectionError,
)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that a command stops like on Ctrl-C: pools and clusters
    are shut down and nothing half-written is committed."""


_TERMINATED = []  # set by the SIGTERM handler: typer may turn the interrupt into exit code 130


def _on_sigterm(signum, frame) -> None:
    _TERMINATED.append(signum)
    raise Terminated()


def _terminated() -> int:
    print("error: terminated", file=sys.stderr)
    return 128 + signal.SIGTERM


def _click_exceptions() -> tuple[type[BaseException], ...]:
    """The ClickException classes typer raises: its vendored copy of click (typer >= 0.20) and click's own."""
    found: list[type[BaseException]] = []
    try:
        from typer._click.exceptions import ClickException as vendored

        found.append(vendored)
    except ImportError:  # pragma: no cover - an older typer that uses click itself
        pass
    try:
        import click

        found.append(click.exceptions.ClickException)
    except ImportError:  # pragma: no cover
        pass
    return tuple(found)


def one_line(text: object) -> str:
    """``text`` on one line (newlines and runs of blanks folded to a single space)."""
    return " ".join(str(text).split())


def _usage_error(exc: BaseException) -> int:
    if type(exc).__name__ == "NoArgsIsHelpError":
        # `rbs` (or `rbs dataset`) alone: the help is the answer, not an error
        print(exc.format_message())
        return 0
    ctx = getattr(exc, "ctx", None)
    hint = f" (see '{ctx.command_path} --help')" if ctx is not None and getattr(exc, "exit_code", 1) == 2 else ""
    print(f"error: {one_line(exc.format_message())}{hint}", file=sys.stderr)
    return int(getattr(exc, "exit_code", 2))


def _register() -> None:
    from .commands import data_cmds, modes_cmds, run_cmds, solver_cmds, surrogate_cmds  # noqa: F401


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``rbs`` console script."""
    _register()
    # the commands register on ``pipelines.cli.app``; under ``python -m pipelines.cli`` this module
    # is ``__main__``, a different object, so take the app from the imported module
    from pipelines.cli import app as registered_app

    previous = signal.getsignal(signal.SIGTERM)
    try:
        signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread (e.g. called from a test's worker thread)
        previous = None
    _TERMINATED.clear()
    try:
        rv = registered_app(args=argv, standalone_mode=False, prog_name="rbs")
    except typer.Exit as exc:
        return _terminated() if _TERMINATED else exc.exit_code
    except (typer.Abort, KeyboardInterrupt):
        if _TERMINATED:
            return _terminated()
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the CLI's contract is one line, not a traceback
        if isinstance(exc, _click_exceptions()):
            return _usage_error(exc)
        from solver.errors import EquilibriumError, SimulationDiverged

        if isinstance(exc, USER_ERRORS + (SimulationDiverged, EquilibriumError, MemoryError)):
            msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
            if isinstance(exc, MemoryError):
                msg = f"out of memory{': ' + str(exc) if str(exc) else ''}; ask for a smaller size"
            print(f"error: {one_line(msg)}", file=sys.stderr)
            return 2
        print(f"error: {type(exc).__name__}: {one_line(exc)}", file=sys.stderr)
        return 1
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    if _TERMINATED:
        return _terminated()
    # typer returns an exit code (130 for Ctrl-C) rather than raising in non-standalone mode
    return rv if isinstance(rv, int) else 0


if __name__ == "__main__":
    sys.exit(main())
