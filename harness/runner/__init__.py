"""The suite runner: cells, executors, leaderboards and figures (``harness run``)."""
