"""python -m s2m.study build | serve | analyze — host a paired-comparison user study (no PyTorch needed).

build   --preset paper --out studies/paper            the paper's design from the held-out corpus split
serve   studies/paper [--db URL] [--port 8765] [--origin URL] [--trusted-proxy ADDR]
                                                      the participant page, the API, the researcher's dashboard
analyze studies/paper [--db URL | --data export.json] [--out DIR] [--simulate N]
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import sys
from pathlib import Path

from s2m import paths
from s2m.study.spec import SpecError
from s2m.study.spec import load as load_spec


def default_db(folder: Path) -> str:
    return f"sqlite:///{(Path(folder) / 'study.sqlite').resolve()}"


def serve_problem(a) -> str | None:
    """Why these serve options are refused, or None."""
    from s2m.study.net import NetError, check_origin, is_loopback, networks

    if a.behind_proxy:
        return (
            "--behind-proxy is gone: it believed any client's X-Forwarded-For. Name the proxy instead: "
            "--trusted-proxy 127.0.0.1 (its address as this server sees it; repeatable)"
        )
    try:
        a.origin = [check_origin(o) for o in a.origin]
        networks(tuple(a.trusted_proxy))
    except NetError as e:
        return str(e)
    if not is_loopback(a.host) and not a.origin:
        return (
            f"--host {a.host} reaches beyond this machine: name the address participants open with --origin "
            f"(e.g. --origin http://{a.host if a.host not in ('0.0.0.0', '::') else 'HOSTNAME'}:{a.port}); the "
            "server answers only to the host names of its origins and loopback's"
        )
    return None


def public_base(a) -> str:
    """The address participants open: the first --origin, else the bound address (one the server answers to)."""
    from s2m.study.net import bind_name

    if a.origin:
        return a.origin[0]
    return f"http://{bind_name(a.host) or 'localhost'}:{a.port}"


def cmd_serve(a) -> int:
    import uvicorn

    from s2m.study.conn import server_config
    from s2m.study.db import Store
    from s2m.study.server import make_app

    if (why := serve_problem(a)) is not None:
        print(f"error: {why}", file=sys.stderr)
        return 2
    spec = load_spec(a.spec)
    password = os.environ.get("S2M_STUDY_PASSWORD") or secrets.token_urlsafe(12)
    dist = Path(a.dist) if a.dist else paths.repo() / "dist"
    if not (dist / "study.html").exists():
        print(f"error: {dist}/study.html is missing: build the page first (npm run build)", file=sys.stderr)
        return 2
    store = Store(a.db or default_db(a.spec))
    app = make_app(
        spec,
        Path(a.spec),
        store,
        password=password,
        dist=dist,
        origins=tuple(a.origin),
        trusted_proxies=tuple(a.trusted_proxy),
        rate_ip=(a.ip_rate, 6 * a.ip_rate) if a.ip_rate > 0 else None,
        rate_files=(a.file_rate, 20 * a.file_rate) if a.file_rate > 0 else None,
        bind=a.host,
    )
    shown = "(from S2M_STUDY_PASSWORD)" if os.environ.get("S2M_STUDY_PASSWORD") else password
    base = public_base(a)
    print(
        f"study {spec['id']}: participants at {base}/study.html ; researcher at {base}/admin (user any, password "
        f"{shown}); database {store.url.split('@')[-1]}",
        flush=True,
    )
    config = server_config(
        app,
        host=a.host,
        port=a.port,
        max_connections=a.max_connections,
        per_address=a.max_connections_per_address,
        trusted=tuple(a.trusted_proxy),
    )
    uvicorn.Server(config).run()
    return 0


def cmd_analyze(a) -> int:
    from s2m.study import analyze

    spec = load_spec(a.spec)
    if a.simulate:
        print(analyze.simulate_md(spec, a.simulate, a.prefer, a.ties))
        return 0
    if a.data:
        data = json.loads(Path(a.data).read_text())
    else:
        from s2m.study.db import Store

        data = Store(a.db or default_db(a.spec)).export(spec["id"])
    out = Path(a.out or Path(a.spec) / "report")
    res = analyze.write(spec, data, out, bootstrap=a.bootstrap)
    print(f"wrote {out / 'report.md'} ({res['participants']['included']} participants included)")
    if res["warning"]:
        print(f"warning: {res['warning']}", file=sys.stderr)
    return 0


def cmd_build(a) -> int:
    from s2m.study import build

    return build.main(a)


def add_serve_arguments(s) -> None:
    s.add_argument("spec", type=Path)
    s.add_argument("--db", help="database URL (default: SQLite in the spec's folder; postgresql://… for scale)")
    s.add_argument("--host", default="127.0.0.1")
    s.add_argument("--port", type=int, default=8765)
    s.add_argument("--dist", help="the built page (default: the repository's dist/, from npm run build)")
    s.add_argument(
        "--origin",
        action="append",
        default=[],
        metavar="URL",
        help="a public origin of the page, e.g. https://study.example.org (repeatable; needed with a --host beyond "
        "loopback): the server answers only to these host names and loopback's, and takes answers from these origins",
    )
    s.add_argument(
        "--ip-rate",
        type=float,
        default=20,
        help="requests per second from one address (bursts of 6×; 0: no limit, e.g. a lab behind one NAT)",
    )
    s.add_argument(
        "--trusted-proxy",
        action="append",
        default=[],
        metavar="ADDR",
        help="a reverse proxy's address or network (repeatable): its X-Forwarded-For and X-Forwarded-Proto are "
        "believed, nobody else's",
    )
    s.add_argument("--max-connections", type=int, default=1000, help="open connections before new ones get 503")
    s.add_argument(
        "--max-connections-per-address",
        type=int,
        default=64,
        help="open connections from one address before its new ones get 503 (0: no cap, e.g. a lab behind one NAT; "
        "a --trusted-proxy is never capped)",
    )
    s.add_argument(
        "--file-rate",
        type=float,
        default=10,
        help="stimulus and page-file downloads per second from one address (bursts of 20×; 0: no limit)",
    )
    s.add_argument("--behind-proxy", action="store_true", help=argparse.SUPPRESS)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.study", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="make a study spec and its stimuli")
    from s2m.study.build import add_arguments

    add_arguments(b)
    add_serve_arguments(sub.add_parser("serve", help="host the study"))
    z = sub.add_parser("analyze", help="the statistics report")
    z.add_argument("spec", type=Path)
    z.add_argument("--db")
    z.add_argument("--data", type=Path, help="an /admin/export.json download instead of the database")
    z.add_argument("--out", type=Path)
    z.add_argument("--bootstrap", type=int, default=1000)
    z.add_argument("--simulate", type=int, metavar="N", help="power for N participants, before launch")
    z.add_argument("--prefer", type=float, default=0.7, help="assumed preference for --simulate")
    z.add_argument("--ties", type=float, default=0.2, help="assumed share of undecided for --simulate")
    a = ap.parse_args(argv)
    try:
        return {"build": cmd_build, "serve": cmd_serve, "analyze": cmd_analyze}[a.cmd](a)
    except SpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
