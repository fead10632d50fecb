"""One job runner for long work: a generator yielding progress, driven either by a modal timer
(UI: progress bar, Esc cancels, Blender stays responsive) or by a plain loop (headless, where
modal operators and timers never run)."""

from __future__ import annotations

from typing import Iterator

import bpy

from ..core.render.contracts import Progress


def format_progress(state: Progress) -> str:
    passes = f"pass {state.passes_done}/{state.passes or '?'}"
    text = f"Sampling Lab: {state.label} - {passes}" if state.label else f"Sampling Lab: {passes}"
    return text + (f", ETA {state.eta_s:.0f} s" if state.eta_s is not None else "")


def error_text(exc: Exception) -> str:
    """One report line: a core ValueError as it is, an OSError as 'path: what went wrong'."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or type(exc).__name__}"
    return " ".join(str(exc).split())


def step(job: Iterator[Progress]) -> Progress | None:
    """Advance the job by one item: its progress (a RenderResult at the end), or None once it is finished."""
    return next(job, None)


class JobOperator:
    """Mixin for operators whose work is make_job(context) -> generator of Progress (the last item may be a
    RenderResult)."""

    _timer = None
    _job = None
    cancelled_text = "Sampling Lab: cancelled; finished passes are kept in the checkpoint"  # what Esc leaves

    def make_job(self, context):  # pragma: no cover - overridden
        raise NotImplementedError

    def finish(self, context, state: Progress) -> None:
        """Called once with the last progress state when the job completes."""

    def _start(self, context):
        try:
            self._job = self.make_job(context)
        except (ValueError, OSError, RuntimeError) as exc:
            self.report({"ERROR"}, error_text(exc))
            return False
        self._state = Progress(0, 0)
        return True

    def _advance(self, context) -> str:
        try:
            item = step(self._job)
        except (ValueError, OSError, RuntimeError) as exc:
            self.report({"ERROR"}, error_text(exc))
            return "CANCELLED"
        if item is not None:
            self._state = item
            return "RUNNING"
        self.finish(context, self._state)
        return "FINISHED"

    def execute(self, context):
        """Synchronous path: headless, or when called from a script."""
        if not self._start(context):
            return {"CANCELLED"}
        while True:
            outcome = self._advance(context)
            if outcome != "RUNNING":
                return {outcome}

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        if not self._start(context):
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.05, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        wm = context.window_manager
        if event.type == "ESC":
            self._job.close()  # finished passes stay in the checkpoint
            self._stop(context)
            self.report({"WARNING"}, self.cancelled_text)
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        outcome = self._advance(context)
        wm.progress_update(int(100 * self._state.passes_done / (self._state.passes or 1)))
        context.workspace.status_text_set(format_progress(self._state))
        if outcome == "RUNNING":
            return {"RUNNING_MODAL"}
        self._stop(context)
        return {outcome}

    def _stop(self, context):
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        context.workspace.status_text_set(None)
