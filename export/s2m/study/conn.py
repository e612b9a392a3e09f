"""What one client can hold of the study server, bounded where connections are made (uvicorn's h11 protocol):

- a request head must arrive whole within header_seconds of the connection opening (or of its previous response),
  else the connection is closed: idle and half-open connections do not pile up;
- a head is at most HEAD_BYTES, counted on the request as parsed, however its bytes arrived (one write or many;
  h11 itself bounds only what is still incomplete): a larger one is answered 431;
- at most per_address connections are open from one address (an IPv6 address counts by its /64; a trusted
  proxy's are not counted: it speaks for many clients, and its own limits apply), and at most total in all; a
  connection beyond either is answered 503 with Retry-After at once and closed, so one address that floods the
  server leaves room for everyone else.
`server_config` is the uvicorn configuration `serve` runs with, and the tests.
"""

from __future__ import annotations

import json
from collections import Counter

import h11
import uvicorn
from uvicorn.protocols.http.h11_impl import H11Protocol

from s2m.study.net import address_key, in_networks, networks
from s2m.study.spec import study_contract

HEAD_BYTES = 16 * 1024


def plain_response(status: int, reason: str, message: str, **headers: str) -> bytes:
    """A whole HTTP/1.1 response that closes its connection, JSON {error: message}."""
    body = json.dumps({"error": message}).encode()
    head = [f"HTTP/1.1 {status} {reason}", "Content-Type: application/json", f"Content-Length: {len(body)}"]
    head += [f"{k.replace('_', '-')}: {v}" for k, v in headers.items()] + ["Connection: close", "", ""]
    return "\r\n".join(head).encode() + body


def head_size(event: h11.Request) -> int:
    """The bytes of a request head as sent (request line and header lines)."""
    return len(event.method) + len(event.target) + 12 + sum(len(k) + len(v) + 4 for k, v in event.headers)


class HeadLimited(h11.Connection):
    """h11's connection, refusing a request whose head is over HEAD_BYTES: once it is parsed (it came in one write)
    or while it is still incomplete (h11's max_incomplete_event_size)."""

    too_large = False

    def next_event(self):
        try:
            event = super().next_event()
        except h11.RemoteProtocolError as e:
            self.too_large = e.error_status_hint == 431  # h11's own bound on a head still incomplete
            raise
        if isinstance(event, h11.Request) and head_size(event) > HEAD_BYTES:
            self.too_large = True
            raise h11.RemoteProtocolError("request head too large", error_status_hint=431)
        return event


class Guarded(H11Protocol):
    """uvicorn's h11 protocol with the deadline, the head limit and the connection caps above; guarded_protocol
    gives each server its own subclass (its limits, and the counts of its open connections)."""

    header_seconds: float = 10.0
    per_address: int = 64
    total: int = 1000
    nets: tuple = ()
    open_from: Counter[str]  # address → open connections (this server's, on its one event loop)
    everyone: list[int]  # [open connections in all]
    timer = None
    counted: str | None = None

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.conn = HeadLimited(h11.SERVER, max_incomplete_event_size=HEAD_BYTES)

    def _arm(self) -> None:
        if self.timer is None:
            self.timer = self.loop.call_later(self.header_seconds, self._expire)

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

    def _over_cap(self, address: str) -> str | None:
        if self.everyone[0] >= self.total:
            return "The study server has too many open connections; try again in a few seconds."
        trusted = in_networks(self.client[0], self.nets) if self.client else False
        if self.per_address and not trusted and self.open_from[address] >= self.per_address:
            return f"Too many open connections from this address (at most {self.per_address}); close some and retry."
        return None

    def connection_made(self, transport) -> None:
        super().connection_made(transport)
        address = address_key(self.client[0]) if self.client else "?"
        if (why := self._over_cap(address)) is not None:
            transport.write(plain_response(503, "Service Unavailable", why, Retry_After="10"))
            transport.close()
            return
        self.counted = address
        self.open_from[address] += 1
        self.everyone[0] += 1
        self._arm()

    def data_received(self, data: bytes) -> None:
        if self.counted is None:
            return  # refused at connection: nothing it sends is read
        if self._waiting():
            self._arm()
        super().data_received(data)
        if not self._waiting():
            self._disarm()

    def send_400_response(self, msg: str) -> None:
        if not self.conn.too_large:
            super().send_400_response(msg)
            return
        why = f"The request's head is larger than {HEAD_BYTES} bytes; send shorter headers."
        self.transport.write(plain_response(431, "Request Header Fields Too Large", why))
        self.transport.close()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if self._waiting() and not self.transport.is_closing():
            self._arm()

    def connection_lost(self, exc) -> None:
        self._disarm()
        if self.counted is not None:
            self.open_from[self.counted] -= 1
            if self.open_from[self.counted] <= 0:
                del self.open_from[self.counted]
            self.everyone[0] -= 1
            self.counted = None
        super().connection_lost(exc)


def guarded_protocol(header_seconds: float, per_address: int, total: int, trusted=()) -> type[H11Protocol]:
    """The Guarded protocol of one server: its limits, and counters of its own."""
    limits = {"header_seconds": header_seconds, "per_address": per_address, "total": total}
    state = {"nets": networks(tuple(trusted)), "open_from": Counter(), "everyone": [0]}
    return type("GuardedServer", (Guarded,), {**limits, **state})


def server_config(
    app,
    *,
    host: str,
    port: int,
    header_seconds: float | None = None,
    keep_alive_seconds: int = 15,
    max_connections: int = 1000,
    per_address: int = 64,
    trusted: tuple[str, ...] = (),
    backlog: int = 2048,
    log_level: str = "warning",
) -> uvicorn.Config:
    """The uvicorn settings `serve` runs with (and the tests): the bounds above, idle keep-alive connections closed
    after keep_alive_seconds. per_address 0: no cap per address (a lab behind one NAT). Forwarded headers are the
    app's (s2m.study.net.ProxyHeaders), not uvicorn's."""
    limits = study_contract()["limits"]
    return uvicorn.Config(
        app,
        host=host,
        port=port,
        http=guarded_protocol(header_seconds or limits["headerSeconds"], per_address, max_connections, trusted),
        ws="none",
        lifespan="off",
        timeout_keep_alive=keep_alive_seconds,
        h11_max_incomplete_event_size=HEAD_BYTES,
        limit_concurrency=max_connections + 1,  # a backstop: the protocol refuses connections over the cap first
        backlog=backlog,
        proxy_headers=False,
        server_header=False,
        log_level=log_level,
    )
