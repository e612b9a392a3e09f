"""`python -m s2m.data.import SRC` — see s2m.data.importer (this module's name is a Python keyword)."""

from .importer import main

if __name__ == "__main__":
    raise SystemExit(main())
