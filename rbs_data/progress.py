"""A progress bar for generation: cases done / total, failures, rate [cases/s] and time left (rich)."""

from __future__ import annotations

from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.text import Text


def _console() -> Console:
    """stderr; when it is not a terminal (a log file, CI) wide enough that no column is cut off."""
    console = Console(stderr=True)
    return console if console.is_terminal else Console(stderr=True, width=160)


class _RateColumn(ProgressColumn):
    def render(self, task) -> Text:
        speed = task.finished_speed or task.speed
        return Text("--/s" if speed is None else f"{speed:.2f}/s", style="progress.data.speed")


class GenerationProgress:
    """Context manager; ``advance(n_cases, n_failed)`` after each committed chunk. ``enabled=False`` is silent."""

    def __init__(self, total: int, description: str, enabled: bool = True):
        self.enabled = enabled and total > 0
        self.failed = 0
        self._progress = None
        if self.enabled:
            self._progress = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("cases, [red]{task.fields[failed]} failed"),
                _RateColumn(),
                TimeElapsedColumn(),
                TextColumn("elapsed,"),
                TimeRemainingColumn(),
                TextColumn("left"),
                console=_console(),
                transient=False,
            )
            # the description is text ("default [processes x2]"), not rich markup
            self._task = self._progress.add_task(escape(description), total=total, failed=0)

    def __enter__(self) -> "GenerationProgress":
        if self._progress is not None:
            self._progress.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.stop()

    def advance(self, n_cases: int, n_failed: int) -> None:
        self.failed += n_failed
        if self._progress is not None:
            self._progress.update(self._task, advance=n_cases, failed=self.failed)
