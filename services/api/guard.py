"""What the API checks of every request before a route sees it, and adds to every answer.

- Writes (POST, PUT, PATCH, DELETE) from a browser page of another site are
  refused: a request whose ``Origin`` is not this server's own ``Host`` gets
  403, and a write with a body that is not ``application/json`` gets 415 (a
  cross-site HTML form can send only form encodings and plain text), so a page
  on another site cannot submit or cancel studies even when no token is set.
- Every answer carries the usual security headers (no MIME sniffing, no
  framing, no referrer, a content security policy that lets the status page
  load only its own scripts).

The ``Host`` check against DNS rebinding is Starlette's ``TrustedHostMiddleware``
(:func:`services.api.create_app`, ``allowed_hosts``).
"""

import json
from urllib.parse import urlsplit

from services.api.routes.page import INLINE_SCRIPTS

WRITES = {"POST", "PUT", "PATCH", "DELETE"}
SECURITY_HEADERS = [
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"no-referrer"),
    (b"cross-origin-opener-policy", b"same-origin"),
]
#: The status page: its own scripts only (its files, and its one inline script by
#: hash). The API's ``/docs`` page starts Swagger UI with an inline script (its
#: assets are served by this server, never by a CDN).
PAGE_POLICY = (
    b"default-src 'self'; script-src 'self'"
    + b"".join(b" '%s'" % h.encode() for h in INLINE_SCRIPTS)
    + b"; style-src 'self' 'unsafe-inline'; "
    b"img-src 'self' data:; frame-ancestors 'none'; form-action 'none'"
)
DOCS_POLICY = (
    b"default-src 'self'; script-src 'self' 'unsafe-inline'; style-src 'self' 'unsafe-inline'; "
    b"img-src 'self' data:; frame-ancestors 'none'"
)


class RequestGuard:
    """ASGI middleware: cross-site writes refused, security headers on every answer."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        headers = dict(scope.get("headers") or [])
        refused = _refusal(scope["method"], headers) if scope["method"] in WRITES else None
        policy = DOCS_POLICY if scope["path"] == "/docs" else PAGE_POLICY

        async def secured(message):
            if message["type"] == "http.response.start":
                message = {**message, "headers": [
                    *message.get("headers", []), *SECURITY_HEADERS,
                    (b"content-security-policy", policy),
                ]}
            await send(message)

        if refused is not None:
            status, detail = refused
            return await _answer(secured, status, detail)
        return await self.app(scope, receive, secured)


def _refusal(method: str, headers: dict[bytes, bytes]) -> tuple[int, str] | None:
    """Why a write is refused (status, reason), or None."""
    origin = headers.get(b"origin")
    if origin is not None:
        host = headers.get(b"host", b"").decode("latin-1").lower()
        origin_host = urlsplit(origin.decode("latin-1")).netloc.lower()
        if origin_host != host:
            return 403, f"cross-origin {method} refused (Origin is not this server)"
    content_type = headers.get(b"content-type")
    has_body = headers.get(b"content-length", b"0") != b"0" or b"transfer-encoding" in headers
    if content_type is not None or has_body:
        media = (content_type or b"").split(b";")[0].strip().lower()
        if media != b"application/json":
            return 415, "writes take a JSON body (Content-Type: application/json)"
    return None


async def _answer(send, status: int, detail: str) -> None:
    body = json.dumps({"detail": detail}).encode()
    await send({
        "type": "http.response.start",
        "status": status,
        "headers": [(b"content-type", b"application/json"),
                    (b"content-length", b"%d" % len(body))],
    })
    await send({"type": "http.response.body", "body": body})
