"""The course as a static book: build it, serve it, zip it (``berkeley book``).

The book (``book/``, jupyter-book 1) must work offline and wherever it is published, so
every script a page loads is served from the built site itself. :func:`build`:

1. ``npm ci`` in ``book/`` when ``book/node_modules`` is missing or was installed from
   another ``package-lock.json`` (MathJax 3, require.js, the ipywidgets HTML manager;
   fetched from the npm registry, never committed).
2. Copy what the pages need from ``node_modules`` into ``book/vendor/`` (git-ignored),
   which ``book/_config.yml`` lists in ``html_static_path``.
3. ``jupyter-book build -W --keep-going --all book``: every notebook executed (once: the
   tests read the build's record, ``book/_build/execution.json``, instead of executing
   the notebooks a second time), every warning an error, every page rebuilt.

:func:`serve` serves the built site on localhost; :func:`zip_site` writes it as one
archive that a classroom without internet unpacks and opens from disk (``file://``):
``index.html`` at the archive's top folder, every link relative.

Every function takes the book's folder (or its built site) as an argument, as
``berkeley book --book DIR`` does (default: ``book`` in the working folder): the
package never looks for a checkout around itself. ``scripts/build_book.py`` and
``.github/workflows/book.yml`` call the same code (``berkeley book``).
"""

from __future__ import annotations

import functools
import hashlib
import http.server
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path
from typing import Any

from berkeley._package import import_root

# The archive's default name, and its top folder (what a student's unzip creates).
ZIP_NAME = "berkeley-book.zip"
ZIP_FOLDER = "berkeley-book"

# What each page may load: (package folder in node_modules, what to copy, vendor folder).
# MathJax is copied whole: its fonts and TeX extensions are fetched on demand. Each
# package keeps its licence (LICENSE, or the package.json that names it). Left out:
# source maps, and the manager's bundles the pages never load (embed-amd.js holds it all).
ASSETS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("mathjax", ("es5", "LICENSE"), "mathjax"),
    ("requirejs", ("require.js", "package.json"), "require"),
    ("@jupyter-widgets/html-manager", ("dist", "package.json"), "html-manager"),
)

_UNUSED = shutil.ignore_patterns("*.map", "embed.js", "libembed-amd.js")


class BookError(RuntimeError):
    """A tool the build needs is missing (npm, jupyter-book), or there is no book."""


def _say(text: str) -> None:
    print(f"berkeley book: {text}", flush=True)


def _book_dir(book: Path | str) -> Path:
    book = Path(book)
    if not (book / "_config.yml").is_file():
        raise BookError(f"book must be a folder with a _config.yml, got {book}")
    return book


def html_of(book: Path | str) -> Path:
    """Return where :func:`build` writes the site of ``book``: ``book/_build/html``.

    A ``BookError`` if ``book`` is not a book's folder (one with a ``_config.yml``).
    """
    return _book_dir(book) / "_build" / "html"


def execution_record(book: Path | str) -> Path:
    """Return ``book/_build/execution.json``, written by ``book/_ext/execution.py``: how
    each notebook's execution went in the last build."""
    return Path(book) / "_build" / "execution.json"


def lock_digest(book: Path | str) -> str:
    """Return the SHA-256 of ``book/package-lock.json``."""
    return hashlib.sha256((_book_dir(book) / "package-lock.json").read_bytes()).hexdigest()


def ensure_node_modules(book: Path | str) -> None:
    """Run ``npm ci`` in ``book`` unless ``node_modules`` was installed from its lock."""
    book = _book_dir(book)
    stamp = book / "node_modules" / ".berkeley-lock-sha256"
    digest = lock_digest(book)
    if stamp.is_file() and stamp.read_text().strip() == digest:
        return
    npm = shutil.which("npm")
    if npm is None:
        raise BookError("npm not found; install Node.js (Debian package npm)")
    _say(f"npm ci in {book}")
    # --ignore-scripts: the assets are plain files; no package needs to run code.
    subprocess.run([npm, "ci", "--ignore-scripts", "--no-audit", "--no-fund"], cwd=book, check=True)
    stamp.write_text(digest + "\n")


def copy_assets(book: Path | str) -> None:
    """Fill ``book/vendor/`` afresh from ``book/node_modules`` (see ``ASSETS``)."""
    book = _book_dir(book)
    vendor = book / "vendor"
    shutil.rmtree(vendor, ignore_errors=True)
    for package, items, target in ASSETS:
        for item in items:
            source = book / "node_modules" / package / item
            if source.is_dir():
                shutil.copytree(source, vendor / target, dirs_exist_ok=True, ignore=_UNUSED)
            else:
                (vendor / target).mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, vendor / target / source.name)


def jupyter_book() -> str:
    """Return the ``jupyter-book`` executable of this Python, else the one on PATH."""
    beside = Path(sys.executable).with_name("jupyter-book")
    found = str(beside) if beside.is_file() else shutil.which("jupyter-book")
    if found is None:
        raise BookError("jupyter-book not found; pip install -e '.[book]'")
    return found


def warm_matplotlib() -> None:
    """Build matplotlib's font cache now, outside the notebooks.

    On a fresh machine the first ``import matplotlib.pyplot`` says "Matplotlib is
    building the font cache" on stderr; inside a notebook cell that is stderr output,
    which ``book/_config.yml`` (``stderr_output: warn``) turns into a failed build.
    """
    subprocess.run([sys.executable, "-c", "import matplotlib.pyplot"], check=True)


def wake_after_send() -> None:
    """Make kernel clients in this process see a reply that lands while they send.

    A cell with an Output widget (``interact``, as notebook 04 has) makes nbclient send
    comm messages on the shell channel while it awaits that cell's ``execute_reply`` on
    the same socket. jupyter_client's ``Session.send`` sends on a blocking shadow of the
    asyncio socket, and a send runs libzmq's pending commands, which clears the socket's
    edge-triggered ``ZMQ_FD``: a reply that has just arrived is then never announced to
    the event loop, and the client finds it only when its poll times out, so the cell
    waits the whole cell timeout (for ever, with none; nbclient issue #312, open). The
    newest releases do this (jupyter_client 8.10.0, its shadow send since 7.x at least;
    nbclient 0.11.0; pyzmq 27.3.0), and ipykernel 6 needs jupyter_client 8: no pin helps.

    The remedy libzmq documents: read ``ZMQ_EVENTS`` after a send. pyzmq's asyncio
    socket, on that read, wakes a poll waiting on a message already there. This wraps
    ``AsyncZMQSocketChannel.send`` so (once per process; calling again does nothing).
    Installed by ``conftest.py`` for nbmake and by :func:`setup` for the book build.
    ``benchmarks/bench_notebook_stalls.py --wake`` measures it.
    """
    import zmq
    from jupyter_client.channels import AsyncZMQSocketChannel

    plain_send = AsyncZMQSocketChannel.send
    if getattr(plain_send, "wakes_after_send", False):
        return

    @functools.wraps(plain_send)
    def send(self: AsyncZMQSocketChannel, msg: dict[str, Any]) -> None:
        plain_send(self, msg)
        self.socket.get(zmq.EVENTS)  # the asyncio socket's get: wakes a waiting poll

    # a patch of a class's method, on purpose; its send is typed as the base class's
    send.wakes_after_send = True  # type: ignore[attr-defined]
    AsyncZMQSocketChannel.send = send  # type: ignore[method-assign, assignment]


def setup(app: object) -> dict[str, bool]:
    """Sphinx extension (``book/_config.yml``): :func:`wake_after_send` in the build."""
    wake_after_send()
    return {"parallel_read_safe": True, "parallel_write_safe": True}


def _importable_from_here() -> dict[str, str]:
    """``PYTHONPATH`` with the folder this package was imported from in front, so that
    the notebooks' kernels import the same berkeley, whoever started the build (nothing
    is added when that folder is the installation's own site-packages)."""
    here = str(import_root())
    installed = {sysconfig.get_paths()[key] for key in ("purelib", "platlib")}
    paths = [] if here in installed else [here]
    return {"PYTHONPATH": os.pathsep.join(filter(None, [*paths, os.environ.get("PYTHONPATH")]))}


def build(book: Path | str) -> int:
    """Build the whole site into ``book/_build/html``; return jupyter-book's exit code.

    On failure, prints where the reports of failing cells are
    (``book/_build/html/reports/``).
    """
    book = _book_dir(book)
    ensure_node_modules(book)
    copy_assets(book)
    warm_matplotlib()
    reports = book / "_build" / "html" / "reports"
    shutil.rmtree(reports, ignore_errors=True)  # only this build's failures are listed
    execution_record(book).unlink(missing_ok=True)
    command = [jupyter_book(), "build", "-W", "--keep-going", "--all", str(book)]
    _say(" ".join(command[1:]))
    env = {**os.environ, **_importable_from_here()}
    code = subprocess.run(command, cwd=book.parent, env=env).returncode
    if code != 0:
        found = sorted(reports.rglob("*.log")) if reports.is_dir() else []
        _say(f"FAILED (exit {code}); the warnings above say why")
        print(f"reports of failing cells go to {reports}/", *found, sep="\n  ", flush=True)
    else:
        _say(f"done, open {book / '_build' / 'html' / 'index.html'}")
    return code


def _site(html: Path | str) -> Path:
    html = Path(html)
    if not (html / "index.html").is_file():
        raise BookError(f"html must be a built site (index.html), got {html}; run berkeley book")
    return html


def make_server(
    html: Path | str, port: int = 8000, host: str = "127.0.0.1", quiet: bool = False
) -> http.server.ThreadingHTTPServer:
    """An HTTP server of the built site on ``host:port`` (``port=0``: a free one).

    Call ``serve_forever()`` on it (``shutdown()`` from another thread stops it).
    A missing page answers with the site's ``404.html``.
    """
    site = _site(html)

    class Handler(http.server.SimpleHTTPRequestHandler):
        def log_message(self, format: str, *args: object) -> None:
            if not quiet:  # else no line per request
                super().log_message(format, *args)

        def send_error(
            self, code: int, message: str | None = None, explain: str | None = None
        ) -> None:
            page = site / "404.html"
            if code != 404 or not page.is_file():
                super().send_error(code, message, explain)
                return
            body = page.read_bytes()
            self.send_response(404)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            if self.command != "HEAD":
                self.wfile.write(body)

    handler = functools.partial(Handler, directory=str(site))
    return http.server.ThreadingHTTPServer((host, port), handler)


def serve(html: Path | str, port: int = 8000, host: str = "127.0.0.1") -> None:
    """Serve the built site until Ctrl-C."""
    server = make_server(html, port, host)
    _say(f"serving http://{host}:{server.server_address[1]}/ (Ctrl-C stops)")
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


def zip_site(html: Path | str, out: Path | None = None) -> Path:
    """Write the built site as one ZIP archive; return its path.

        Every file of ``html`` goes under one top folder (``berkeley-book/``) except the
        build's bookkeeping (``.buildinfo``, ``.doctrees``), so unpacking gives
        ``berkeley-book/index.html``, which opens from disk: the pages link each other and
        their scripts relatively. ``out`` defaults to ``berkeley-book.zip`` beside ``html``
    (``book/_build/``).
        Files are written in sorted order with their own times, so two archives of one
        build hold the same entries.
    """
    html = _site(html)
    out = html.parent / ZIP_NAME if out is None else Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    files = sorted(
        p for p in html.rglob("*")
        if p.is_file() and p.name != ".buildinfo" and ".doctrees" not in p.parts
    )  # fmt: skip
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for path in files:
            archive.write(path, f"{ZIP_FOLDER}/{path.relative_to(html).as_posix()}")
    return out
