import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

FAST = bool(os.environ.get("S2M_FAST"))  # npm run test:fast: no torch, PostgreSQL or corpus voices installed
TRAIN_EXTRA = importlib.util.find_spec("torch") is not None and importlib.util.find_spec("espeakng_loader") is not None
# Test modules that import the train extra (torch, the corpus's speech) at collection; the fast tier leaves them
# out where it is not installed (npm test installs it and runs them all).
NEEDS_TRAIN_EXTRA = [
    "model/test_model.py",
    "model/test_noise.py",
    "model/test_export.py",
    "model/test_group_gan.py",
    "data/test_groups.py",
    "train/*.py",
    "eval/test_evaluate.py",
    "data/test_sample.py",
    "tools/test_portability.py",
]
collect_ignore_glob = NEEDS_TRAIN_EXTRA if FAST and not TRAIN_EXTRA else []


def pytest_collection_modifyitems(config, items):
    """The fast tier skips tests marked train_extra where that extra is not installed."""
    # Why a skip here: the fast tier (npm run test:fast) installs the package without its train extra on purpose,
    # so these tests cannot run in it; npm test installs the extra and runs every one of them (none is skipped there).
    if FAST and not TRAIN_EXTRA:
        skip = pytest.mark.skip(reason="needs the train extra (torch, the corpus's voices): npm test runs it")
        for item in items:
            if "train_extra" in item.keywords:
                item.add_marker(skip)


def fast_tier_skips(what: str) -> None:
    """Skip in the fast tier only: it installs no PostgreSQL and builds no corpus, by design, to stay under a minute
    and a half; npm test has both and runs the test (it never skips here)."""
    if FAST:
        pytest.skip(f"the fast tier has no {what} (npm test runs this)")


def _quick(root: Path, *recipe: str) -> Path:
    for cmd in (
        ["-m", "s2m.data.synth", "--quick", *recipe, "--out", str(root / "sessions")],
        [
            "-m",
            "s2m.data.build",
            "--sessions",
            str(root / "sessions"),
            "--out",
            str(root / "samples"),
            "--test-fraction",
            "0.25",
        ],
    ):
        subprocess.run([sys.executable, *cmd], check=True, capture_output=True)
    return root


@pytest.fixture(scope="session")
def quick_corpus(tmp_path_factory) -> Path:
    """Two 40-second synthetic sessions (python -m s2m.data.synth --quick) and their samples."""
    fast_tier_skips("synthetic corpus")
    return _quick(tmp_path_factory.mktemp("corpus"))


@pytest.fixture(scope="session")
def quick_varied(tmp_path_factory) -> Path:
    """The same with --recipe varied (four engines, casts, rooms and channels)."""
    fast_tier_skips("synthetic corpus")
    return _quick(tmp_path_factory.mktemp("corpus-varied"), "--recipe", "varied")


NARROW_CONV = '{"conv_width": 16, "conv_layers": 2, "disc_hidden": 8}'  # the shipped structure, narrow


@pytest.fixture(scope="session")
def gesture_config():
    """The small conv-GAN training configuration the training, distillation and export tests share: the shipped
    structure made narrow, 2 steps of batch 8 on a corpus, a checkpoint at the end; keyword arguments override its
    fields. Called as gesture_config(corpus, out, **overrides)."""
    from s2m.train.conv_gan import GestureTrainConfig

    def make(corpus: Path, out: Path, **kw):
        base = dict(
            data=str(corpus / "samples"),
            sessions=str(corpus / "sessions"),
            out=str(out),
            model_overrides=NARROW_CONV,
            batch=8,
            steps=2,
            val_every=0,
            checkpoint_every=2,
            log_every=1,
        )
        return GestureTrainConfig(**{**base, **kw})

    return make


def _pg_bin() -> Path:
    """Debian's PostgreSQL server programs (scripts/setup.mjs ensurePostgres installs them for npm test)."""
    import glob
    import os

    where = os.environ.get("S2M_PG_BIN")
    found = [where] if where else sorted(glob.glob("/usr/lib/postgresql/*/bin"), reverse=True)
    for d in found:
        if d and (Path(d) / "initdb").exists():
            return Path(d)
    raise RuntimeError(
        "PostgreSQL's server programs (initdb, pg_ctl) are not installed: npm test installs them (apt-get install "
        "postgresql); or set S2M_PG_BIN to their folder"
    )


@pytest.fixture(scope="session")
def postgres_url(tmp_path_factory):
    """A throwaway PostgreSQL server on loopback (its own cluster in a temporary folder), for the study host."""
    fast_tier_skips("PostgreSQL")
    import os
    import pwd
    import shutil
    import socket
    import tempfile

    bin_ = _pg_bin()
    root = Path(tempfile.mkdtemp(prefix="s2m-pg-"))  # under /tmp itself: the postgres user must reach it
    data = root / "data"
    user = None
    if os.geteuid() == 0:  # PostgreSQL refuses to run as root: the cluster belongs to the postgres user
        user = pwd.getpwnam("postgres")
        os.chown(root, user.pw_uid, user.pw_gid)

    def as_owner(args):
        if user is None:
            return args
        return ["runuser", "-u", "postgres", "--", *args]

    subprocess.run(
        as_owner([str(bin_ / "initdb"), "-D", str(data), "-U", "s2m", "-A", "trust", "--no-sync", "-E", "UTF8"]),
        check=True,
        capture_output=True,
    )
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    opts = f"-p {port} -k {root} -c listen_addresses=127.0.0.1 -c max_connections=200 -c fsync=on"
    subprocess.run(
        as_owner([str(bin_ / "pg_ctl"), "-D", str(data), "-o", opts, "-w", "-l", str(root / "log"), "start"]),
        check=True,
        capture_output=True,
    )
    subprocess.run(
        as_owner([str(bin_ / "createdb"), "-h", "127.0.0.1", "-p", str(port), "-U", "s2m", "study"]),
        check=True,
        capture_output=True,
    )
    try:
        yield f"postgresql+psycopg://s2m@127.0.0.1:{port}/study"
    finally:
        subprocess.run(as_owner([str(bin_ / "pg_ctl"), "-D", str(data), "-m", "fast", "stop"]), capture_output=True)
        shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(params=["sqlite", "postgresql"])
def study_db(request, tmp_path) -> str:
    """The study host's database, once on SQLite (a file in the test's folder) and once on PostgreSQL (the
    throwaway server above, emptied first)."""
    if request.param == "sqlite":
        return f"sqlite:///{tmp_path / 'study.sqlite'}"
    from sqlalchemy import create_engine

    from s2m.study import tables

    url = request.getfixturevalue("postgres_url")
    engine = create_engine(url)
    tables.md.drop_all(engine)
    engine.dispose()
    return url
