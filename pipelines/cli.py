"""The ``rbs`` command line. Each group of commands lives in its own module under
:mod:`pipelines.commands` and registers itself on :data:`app`.

Bad input exits non-zero with a one-line reason (``error: ...``), never a traceback.
"""

from __future__ import annotations

import sys

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Rotor–ball-bearing vibration physics, datasets and surrogates.")

# Errors that are the user's: reported in one line, exit code 2.
USER_ERRORS: tuple[type[BaseException], ...] = (ValueError, KeyError, FileNotFoundError, NotADirectoryError)


def _register() -> None:
    from .commands import data_cmds, solver_cmds, surrogate_cmds, run_cmds  # noqa: F401
    from .commands import modes_cmds  # noqa: F401


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``rbs`` console script."""
    _register()
    # the commands register on ``pipelines.cli.app``; under ``python -m pipelines.cli`` this module
    # is ``__main__``, a different object, so take the app from the imported module
    from pipelines.cli import app as registered_app
    try:
        rv = registered_app(args=argv, standalone_mode=False)
    except typer.Exit as exc:
        return exc.exit_code
    except (typer.Abort, KeyboardInterrupt):
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the CLI's contract is one line, not a traceback
        import click
        if isinstance(exc, click.exceptions.ClickException):
            exc.show()
            return exc.exit_code
        from solver.errors import SimulationDiverged, EquilibriumError
        if isinstance(exc, USER_ERRORS + (SimulationDiverged, EquilibriumError)):
            msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
            print(f"error: {msg}", file=sys.stderr)
            return 2
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    # typer returns an exit code (130 for Ctrl-C) rather than raising in non-standalone mode
    return rv if isinstance(rv, int) else 0


if __name__ == "__main__":
    sys.exit(main())
