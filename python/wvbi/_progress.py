"""``wvbi.run(..., progress="tqdm")``: one tqdm bar per stage (simulate, analyze, aggregate,
report), fed by the sweep's worker threads. Imported only when asked for: tqdm is optional."""

from __future__ import annotations

import threading
from typing import Any

# What each stage counts (src/progress.rs: runs simulated and analysed, tables built, figures).
_UNITS = {"simulate": "run", "analyze": "run", "aggregate": "table", "report": "figure"}

_MISSING = (
    'progress="tqdm" needs the tqdm package (python3 -m pip install tqdm); '
    "or pass a callable progress(stage, done, total)"
)


class TqdmProgress:
    """The callable ``progress(stage, done, total)`` that draws a tqdm bar per stage (the
    notebook widget in Jupyter, text elsewhere: ``tqdm.auto``); ``finish(stage)`` closes that
    stage's bar, ``close()`` every bar still open. Raises ImportError if tqdm is missing."""

    def __init__(self) -> None:
        try:
            from tqdm.auto import tqdm
        except ImportError as e:
            raise ImportError(_MISSING) from e
        self._tqdm = tqdm
        self._bars: dict[str, Any] = {}
        # Calls come from several worker threads (each holding the GIL for its call only).
        self._lock = threading.Lock()

    def __call__(self, stage: str, done: int, total: int) -> None:
        with self._lock:
            bar = self._bars.get(stage)
            if bar is None:
                unit = _UNITS.get(stage, "item")
                bar = self._tqdm(total=total, initial=done, desc=stage, unit=unit)
                self._bars[stage] = bar
                return
            if bar.total != total:
                bar.total = total
                bar.refresh()
            if done > bar.n:
                bar.update(done - bar.n)

    def finish(self, stage: str) -> None:
        with self._lock:
            bar = self._bars.get(stage)
            if bar is not None:
                bar.close()

    def close(self) -> None:
        with self._lock:
            for bar in self._bars.values():
                bar.close()
