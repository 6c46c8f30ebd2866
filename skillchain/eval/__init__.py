"""Evaluation: statistics, per-skill and per-subtask evaluation, reports, plots and videos."""
