"""The paper's experiments (Section V) end to end: runs, figures, metrics and verdicts."""
