"""What the browser tests (the book's pages, JupyterLab) watch on a page."""

from __future__ import annotations

from urllib.parse import urlsplit


class PageProblems:
    """What went wrong on a page, for the browser tests: console errors, uncaught
    errors, failed or refused requests, and any request to another host."""

    def __init__(self, page: object, site: str) -> None:
        self.items: list[str] = []
        host = urlsplit(site).netloc
        page.on("console", lambda m: m.type == "error" and self.items.append(f"console: {m.text}"))
        page.on("pageerror", lambda e: self.items.append(f"uncaught: {e} (in {_thrower(e)})"))
        page.on("requestfailed", lambda r: self.items.append(f"failed: {r.url} {r.failure}"))
        page.on(
            "response",
            lambda r: r.status >= 400 and self.items.append(f"HTTP {r.status}: {r.url}"),
        )
        page.on(
            "request",
            lambda r: (
                urlsplit(r.url).scheme in ("http", "https", "ws", "wss")
                and urlsplit(r.url).netloc != host
                and self.items.append(f"another host: {r.url}")
            ),
        )


def _thrower(error: object) -> str:
    """The function an uncaught error was thrown in: its stack's first frame's name."""
    for line in (getattr(error, "stack", "") or "").splitlines()[1:]:
        words = line.strip().split()
        if len(words) >= 2 and words[0] == "at":
            return words[1]
    return "?"
