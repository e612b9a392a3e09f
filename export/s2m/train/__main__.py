"""`python -m s2m.train`: the paper's recipe (s2m.train.paper); `python -m s2m.train.conv_gan` trains the
non-regressive generators."""

from s2m.train.paper import main

raise SystemExit(main())
