"""The old name of s2m.train.conv_gan (the shipped conv-GAN generator's training), kept for one release so that the
commands recorded in earlier model metadata still run; CHANGELOG.md says when it goes."""

import sys

from s2m.train.conv_gan import main

if __name__ == "__main__":
    print("s2m.train.gesture is now s2m.train.conv_gan (this name goes in the next release)", file=sys.stderr)
    raise SystemExit(main())
