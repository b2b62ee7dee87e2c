"""Progress display of an experiment: runs done, failures, elapsed time and ETA.

Drawn with ``rich`` on stderr, and only when stderr is a terminal (a log file or a pipe gets
nothing). ``rich`` is imported only when the display is shown.
"""

from __future__ import annotations

import sys
from types import TracebackType
from typing import Any


class RunProgress:
    """Context manager counting finished runs.

    Parameters
    ----------
    experiment
        Name shown in front of the bar.
    total
        Number of runs in the experiment (including those already finished).
    completed
        Runs already finished before this call (reused records).
    enabled
        Show the display; it is still left off when stderr is not a terminal.
    """

    def __init__(self, experiment: str, total: int, completed: int, enabled: bool) -> None:
        self.experiment = experiment
        self.total = total
        self.completed = completed
        self.failed = 0
        self.enabled = enabled and sys.stderr.isatty()
        self._progress: Any = None
        self._task: Any = None

    def __enter__(self) -> RunProgress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._progress = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("runs, {task.fields[failed]} failed"),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=False,
            )
            self._progress.start()
            self._task = self._progress.add_task(
                self.experiment, total=self.total, completed=self.completed, failed=0
            )
        return self

    def advance(self, *, failed: bool) -> None:
        """Count one more finished run (``failed`` if it raised)."""
        self.completed += 1
        self.failed += int(failed)
        if self._progress is not None:
            self._progress.update(self._task, advance=1, failed=self.failed)

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None
