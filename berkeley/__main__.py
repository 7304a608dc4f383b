"""``python -m berkeley``: the ``berkeley`` command (:mod:`berkeley.cli`)."""

from berkeley.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
