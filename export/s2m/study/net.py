"""The study server's network edge: which proxy's forwarded headers are believed, which host names it answers
to. What a slow, idle or flooding client can hold is bounded by the connection protocol (s2m.study.conn).

Forwarded headers (X-Forwarded-For, X-Forwarded-Proto) are read only when the TCP peer is a trusted proxy; the
client is then the right-most address of X-Forwarded-For that is not itself a trusted proxy (the one the nearest
trusted proxy saw), so entries a client writes into the header itself change nothing.
"""

from __future__ import annotations

import ipaddress
import json
from urllib.parse import urlsplit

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


def in_networks(address: str, nets) -> bool:
    try:
        ip = ipaddress.ip_address(address.strip().strip("[]"))
    except ValueError:
        return False
    return any(ip in n for n in nets)


def address_key(address: str) -> str:
    """What the per-address limits count by: an IPv4 address itself, an IPv6 address by its /64 (one subscriber's
    allocation: an attacker holding one has as many addresses as it likes)."""
    try:
        ip = ipaddress.ip_address(address.strip().strip("[]"))
    except ValueError:
        return address
    if ip.version == 4:
        return str(ip)
    if ip.ipv4_mapped is not None:
        return str(ip.ipv4_mapped)
    return str(ipaddress.ip_network(f"{ip}/64", strict=False))


def forwarded_client(xff: str, nets) -> str | None:
    """The right-most address in X-Forwarded-For that is not a trusted proxy (None when the header is empty)."""
    hops = [h.strip() for h in xff.split(",") if h.strip()]
    for h in reversed(hops):
        if not in_networks(h, nets):
            return h
    return hops[0] if hops else None


class ProxyHeaders:
    """ASGI middleware: the client address and scheme from a trusted proxy's X-Forwarded-For/-Proto."""

    def __init__(self, app, trusted: tuple[str, ...]):
        self.app, self.nets = app, networks(trusted)

    async def __call__(self, scope, receive, send):
        peer = scope.get("client")
        if scope["type"] == "http" and self.nets and peer and in_networks(peer[0], self.nets):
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


def bind_name(bind: str | None) -> str | None:
    """The Host name that reaches a server bound to `bind`: the address itself when it is one address (127.0.0.3,
    ::1 as [::1]), None for a name or a wildcard (0.0.0.0, ::), which are reached by the names in --origin."""
    if not bind:
        return None
    try:
        ip = ipaddress.ip_address(bind.strip("[]"))
    except ValueError:
        return None
    if ip.is_unspecified:
        return None
    return f"[{ip.compressed}]" if ip.version == 6 else ip.compressed


def allowed_hosts(origins: tuple[str, ...], bind: str | None = None) -> frozenset[str]:
    """The host names the server answers to: loopback's, the address it is bound to (an IP literal is no DNS name
    a rebinding page could use), and the names of the researcher's --origin values."""
    own = {n} if (n := bind_name(bind)) else set()
    return LOOPBACK_NAMES | own | {hostname(urlsplit(o).netloc) for o in origins}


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
        why = (
            f"This study server does not answer to the host name {host[:100]!r} (it answers to {names}). "
            "Open the study at its own address; the researcher adds a public name with --origin https://NAME."
        )
        await send_json(send, 421, why)


async def send_json(send, status: int, message: str, **headers: str) -> None:
    """An ASGI response {error: message} from a middleware, not cached; headers as Retry_After="5"."""
    head = [(b"content-type", b"application/json"), (b"cache-control", b"no-store")]
    head += [(k.replace("_", "-").lower().encode(), v.encode()) for k, v in headers.items()]
    await send({"type": "http.response.start", "status": status, "headers": head})
    await send({"type": "http.response.body", "body": json.dumps({"error": message}).encode()})
