"""``berkeley.book.wake_after_send``: a reply that lands while the client sends wakes it.

The scene of the stalls (``benchmarks/bench_notebook_stalls.py``), made deterministic: a
client channel awaits a message; the "kernel" sends it (over inproc, so its arrival is
posted to the client socket's mailbox at once); before the event loop runs, the client
sends on the same socket, as nbclient's Output widget does. That send processes the
mailbox, which clears the socket's edge-triggered FD, so the event loop is never told.
"""

from __future__ import annotations

import asyncio
import itertools
from collections.abc import Callable

import zmq
import zmq.asyncio
from jupyter_client.channels import AsyncZMQSocketChannel
from jupyter_client.session import Session

from berkeley.book import wake_after_send

# Far above the milliseconds a woken poll takes, far below the poll's own timeout.
WAKE_WITHIN_S = 3.0
POLL_TIMEOUT_S = 60.0
_names = itertools.count()


async def _reply_during_send(send: Callable[[AsyncZMQSocketChannel, dict], None]) -> bool:
    """Whether the client's poll wakes for a reply that arrived just before ``send``."""
    context = zmq.asyncio.Context()
    address = f"inproc://wake-after-send-{next(_names)}"
    client = context.socket(zmq.PAIR)
    client.bind(address)
    kernel = zmq.Context.shadow(context.underlying).socket(zmq.PAIR)
    kernel.connect(address)
    session = Session(key=b"")
    channel = AsyncZMQSocketChannel(client, session)
    try:
        waiting = asyncio.ensure_future(channel.get_msg(timeout=POLL_TIMEOUT_S))
        await asyncio.sleep(0.05)  # the poll watches the FD (and libzmq's throttle expires)
        session.send(kernel, "execute_reply", {"status": "ok"})
        send(channel, session.msg("comm_msg", {"data": {}}))  # before the loop runs again
        try:
            reply = await asyncio.wait_for(waiting, WAKE_WITHIN_S)
        except asyncio.TimeoutError:
            return False
        assert reply["msg_type"] == "execute_reply"
        return True
    finally:
        kernel.close(linger=0)
        client.close(linger=0)
        context.term()


def test_a_reply_that_lands_during_a_send_wakes_the_client() -> None:
    wake_after_send()
    assert asyncio.run(_reply_during_send(AsyncZMQSocketChannel.send))


def test_without_it_the_client_sleeps_through_the_reply() -> None:
    """The cause, still there upstream: when this fails, the workaround can go."""

    def plain_send(channel: AsyncZMQSocketChannel, msg: dict) -> None:
        channel.session.send(channel.socket, msg)  # what jupyter_client's send does

    assert not asyncio.run(_reply_during_send(plain_send))


def test_installing_twice_wraps_once() -> None:
    wake_after_send()
    once = AsyncZMQSocketChannel.send
    wake_after_send()
    assert AsyncZMQSocketChannel.send is once
    assert not getattr(once.__wrapped__, "wakes_after_send", False)


def test_it_wakes_every_time() -> None:
    wake_after_send()
    woken = [asyncio.run(_reply_during_send(AsyncZMQSocketChannel.send)) for _ in range(20)]
    assert all(woken), woken
