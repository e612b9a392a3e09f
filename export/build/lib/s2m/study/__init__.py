"""Paired-comparison user studies of generated motion: build, serve, analyze (python -m s2m.study)."""
