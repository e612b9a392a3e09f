"""Evaluation on the held-out test split: the metrics, the baselines, the methods compared, the report and its
plots, real recorded speech, and the face and idle life measures. `python -m s2m.eval` runs it."""
