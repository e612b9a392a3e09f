"""`python -m s2m.eval`: the evaluation on the held-out test split (s2m.eval.evaluate)."""

from s2m.eval.evaluate import main

raise SystemExit(main())
