"""The Python layer check (s2m.tools.layers, run by npm run lint): it finds an import of a higher layer, written
plainly, relatively or inside a function, and a circle; the package itself has neither."""

from pathlib import Path

from s2m.tools import layers


def tree(root: Path, files: dict[str, str]) -> Path:
    for name, code in files.items():
        p = root / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(code)
    return root


def test_it_catches_back_edges_and_circles(tmp_path):
    root = tree(
        tmp_path / "s2m",
        {
            "__init__.py": "",
            "paths.py": "",
            "shared/__init__.py": "",
            "shared/feat.py": "def f():\n    from s2m.model.net import Net  # a lazy import is a dependency too\n",
            "model/__init__.py": "",
            "model/net.py": "from s2m.shared import feat\nclass Net: ...\n",
            "model/a.py": "from s2m.model.b import B\nA = 1\n",
            "model/b.py": "from . import a\nB = 2\n",
            "eval/__init__.py": "",
            "eval/score.py": "from ..train import fit\n",
            "train/__init__.py": "",
            "train/fit.py": "from s2m.eval import score\n",
            "study/__init__.py": "",
            "study/host.py": "from s2m.tools import cli\n",
            "tools/__init__.py": "",
            "tools/cli.py": "import s2m.study.host\n",
        },
    )
    found = layers.problems(root)
    text = "\n".join(found)
    assert "s2m.shared.feat (shared) imports s2m.model.net (model)" in text
    assert "s2m.eval.score (eval) imports s2m.train.fit (train)" in text  # relative
    assert "s2m.study.host (study) imports s2m.tools.cli (tools)" in text  # beside it: neither may import the other
    assert "circle of imports: s2m.model.a ↔ s2m.model.b" in text
    assert any("circle" in f and "s2m.eval.score" in f for f in found)
    assert not any("s2m.model.net (model) imports s2m.shared" in f for f in found)  # downward is fine


def test_an_unknown_subpackage_must_be_placed(tmp_path):
    root = tree(tmp_path / "s2m", {"__init__.py": "", "extra/__init__.py": "", "extra/x.py": ""})
    assert any("not in the layer order" in f for f in layers.problems(root))


def test_the_package_keeps_its_layers():
    assert layers.problems(Path(layers.__file__).resolve().parents[1]) == []
