"""The study server's network edge: which proxy's forwarded headers are believed, which host names it answers
to, and the uvicorn settings that bound what a slow or idle client can hold (headers, bodies, connections).

Forwarded headers (X-Forwarded-For, X-Forwarded-Proto) are read only when the TCP peer is a trusted proxy; the
client is then the right-most address of X-Forwarded-For that is not itself a trusted proxy (the one the nearest
trusted proxy saw), so entries a client writes into the header itself change nothing.
"""

from __future__ import annotations

import ipaddress
import json
from urllib.parse import urlsplit

import uvicorn
from uvicorn.protocols.http.h11_impl import H11Protocol

from s2m.study.spec import study_contract

LOOPBACK_NAMES = frozenset({"localhost", "127.0.0.1", "[::1]"})


class NetError(ValueError):
    pass


def networks(addresses: tuple[str, ...]) -> tuple[ipaddress.IPv4Network | ipaddress.IPv6Network, ...]:
    """--trusted-proxy values (an address or a network such as 10.0.0.0/8) as networks; NetError names a bad one."""
    out = []
    for a in addresses:
        try:
            out.append(ipaddress.ip_network(a.strip(), strict=False))
        except ValueError:
            raise NetError(
                f"--trusted-proxy {a!r} is not an IP address or network (e.g. 127.0.0.1, 10.0.0.0/8)"
            ) from None
    return tuple(out)


def _in(address: str, nets) -> bool:
    try:
        ip = ipaddress.ip_address(address.strip().strip("[]"))
    except ValueError:
        return False
    return any(ip in n for n in nets)


def forwarded_client(xff: str, nets) -> str | None:
    """The right-most address in X-Forwarded-For that is not a trusted proxy (None when the header is empty)."""
    hops = [h.strip() for h in xff.split(",") if h.strip()]
    for h in reversed(hops):
        if not _in(h, nets):
            return h
    return hops[0] if hops else None


class ProxyHeaders:
    """ASGI middleware: the client address and scheme from a trusted proxy's X-Forwarded-For/-Proto."""

    def __init__(self, app, trusted: tuple[str, ...]):
        self.app, self.nets = app, networks(trusted)

    async def __call__(self, scope, receive, send):
        peer = scope.get("client")
        if scope["type"] == "http" and self.nets and peer and _in(peer[0], self.nets):
            headers = [(k.lower(), v.decode("latin-1")) for k, v in scope["headers"]]
            xff = ",".join(v for k, v in headers if k == b"x-forwarded-for")
            proto = [v.split(",")[-1].strip().lower() for k, v in headers if k == b"x-forwarded-proto"]
            scope = dict(scope)
            if (client := forwarded_client(xff, self.nets)) is not None:
                scope["client"] = (client, 0)
            if proto and proto[-1] in ("http", "https"):
                scope["scheme"] = proto[-1]
        await self.app(scope, receive, send)


def check_origin(origin: str) -> str:
    """An --origin value, normalised (scheme://host[:port], no path); NetError says what a bad one lacks."""
    u = urlsplit(origin.strip())
    if u.scheme not in ("http", "https") or not u.hostname or u.path not in ("", "/") or u.query or u.fragment:
        raise NetError(f"--origin {origin!r} must be scheme://host[:port], e.g. https://study.example.org")
    return f"{u.scheme}://{u.netloc.lower()}"


def hostname(host_header: str) -> str:
    """The name of a Host header, lower-case, without its port ('[::1]' keeps its brackets)."""
    h = host_header.strip().lower()
    if h.startswith("["):
        return h[: h.find("]") + 1]
    return h.rsplit(":", 1)[0].rstrip(".") if h.count(":") == 1 else h.rstrip(".")


def allowed_hosts(origins: tuple[str, ...]) -> frozenset[str]:
    """The host names the server answers to: loopback's, and the names of the researcher's --origin values."""
    return LOOPBACK_NAMES | {hostname(urlsplit(o).netloc) for o in origins}


def is_loopback(bind: str) -> bool:
    if bind == "localhost":
        return True
    try:
        return ipaddress.ip_address(bind.strip("[]")).is_loopback
    except ValueError:
        return False


class HostGuard:
    """ASGI middleware: a request whose Host is not one of the study's names is refused with 421 (a page of another
    site whose name was pointed at this machine — DNS rebinding — cannot reach the study)."""

    def __init__(self, app, hosts: frozenset[str]):
        self.app, self.hosts = app, hosts

    async def __call__(self, scope, receive, send):
        if scope["type"] == "http":
            host = next((v.decode("latin-1") for k, v in scope["headers"] if k.lower() == b"host"), "")
            if hostname(host) not in self.hosts:
                await self.refuse(host, send)
                return
        await self.app(scope, receive, send)

    async def refuse(self, host: str, send) -> None:
        names = ", ".join(sorted(self.hosts))
        body = json.dumps(
            {
                "error": f"This study server does not answer to the host name {host[:100]!r} (it answers to {names}). "
                "Open the study at its own address; the researcher adds a public name with --origin https://NAME."
            }
        ).encode()
        await send(
            {
                "type": "http.response.start",
                "status": 421,
                "headers": [(b"content-type", b"application/json"), (b"cache-control", b"no-store")],
            }
        )
        await send({"type": "http.response.body", "body": body})


def deadline_protocol(header_seconds: float) -> type[H11Protocol]:
    """uvicorn's h11 protocol, closing a connection that has not sent a whole request head within header_seconds
    of opening (or of its previous response): idle and half-open connections do not pile up."""

    class HeaderDeadline(H11Protocol):
        timer = None

        def _arm(self) -> None:
            if self.timer is None:
                self.timer = self.loop.call_later(header_seconds, self._expire)

        def _disarm(self) -> None:
            if self.timer is not None:
                self.timer.cancel()
                self.timer = None

        def _waiting(self) -> bool:
            return self.cycle is None or self.cycle.response_complete

        def _expire(self) -> None:
            self.timer = None
            if self._waiting() and not self.transport.is_closing():
                self.transport.close()

        def connection_made(self, transport) -> None:
            super().connection_made(transport)
            self._arm()

        def data_received(self, data: bytes) -> None:
            if self._waiting():
                self._arm()
            super().data_received(data)
            if not self._waiting():
                self._disarm()

        def on_response_complete(self) -> None:
            super().on_response_complete()
            if self._waiting() and not self.transport.is_closing():
                self._arm()

        def connection_lost(self, exc) -> None:
            self._disarm()
            super().connection_lost(exc)

    return HeaderDeadline


def server_config(
    app,
    *,
    host: str,
    port: int,
    header_seconds: float | None = None,
    keep_alive_seconds: int = 15,
    max_connections: int = 1000,
    backlog: int = 2048,
    log_level: str = "warning",
) -> uvicorn.Config:
    """The uvicorn settings `serve` runs with (and the tests): request heads of at most 16 KB sent within
    header_seconds, idle keep-alive connections closed after keep_alive_seconds, and above max_connections open
    connections a new request is answered 503 at once. Forwarded headers are the app's (ProxyHeaders), not uvicorn's."""
    limits = study_contract()["limits"]
    return uvicorn.Config(
        app,
        host=host,
        port=port,
        http=deadline_protocol(header_seconds or limits["headerSeconds"]),
        ws="none",
        lifespan="off",
        timeout_keep_alive=keep_alive_seconds,
        h11_max_incomplete_event_size=16 * 1024,
        limit_concurrency=max_connections,
        backlog=backlog,
        proxy_headers=False,
        server_header=False,
        log_level=log_level,
    )
