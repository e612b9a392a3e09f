"""Training: the paper's recipe (paper, `python -m s2m.train`), the gesture generators (gesture), checkpoints that
resume exactly, the metrics log, and checkpoint selection on the validation split."""
