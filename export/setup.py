"""Packaging hook: a built s2m carries the repository's contracts/*.json (s2m/_contracts), so an installed package
reads the same contract files as the TypeScript client without the checkout. Everything else is in pyproject.toml."""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class WithContracts(build_py):
    def run(self):
        super().run()
        src = Path(__file__).resolve().parent.parent / "contracts"
        dst = Path(self.build_lib) / "s2m" / "_contracts"
        dst.mkdir(parents=True, exist_ok=True)
        for f in sorted(src.glob("*.json")):
            (dst / f.name).write_bytes(f.read_bytes())


setup(cmdclass={"build_py": WithContracts})
