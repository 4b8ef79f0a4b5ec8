"""The progress bar of ``pastil run``: one of the run's hooks (:class:`pastil.run.RunHooks`), in a module of its own so
that ``pastil run --help`` does not import the run (and PyBullet) to define it."""

from __future__ import annotations

from pastil.run import Execution, RunHooks


class RunProgress(RunHooks):
    """A run's progress over its executions (ξ_nc and ξ_corr of each round, then the final one); each execution
    announces itself, so the one before it is done."""

    def __init__(self, label: str):
        self.label, self.bar = label, None

    def on_execution(self, execution: Execution) -> None:
        from pastil._util.progress import bar

        stage = execution.stage
        if self.bar is None:
            self.bar = bar(2 * stage.rounds + 1, self.label, "execution")
        else:
            self.bar.update(1)
        self.bar.set_postfix_str(f"round {min(stage.round_index + 1, stage.rounds)}/{stage.rounds} {stage.name}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.update(1)
            self.bar.close()
