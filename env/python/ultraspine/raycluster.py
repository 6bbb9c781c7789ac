"""Ray connection, shared by the sweeps (``ultraspine bench --ray``) and RLlib training
(``ultraspine train --backend rllib``): importing Ray with a clear message when it is
missing, and starting or joining a cluster with an unreachable address refused at once."""

from __future__ import annotations

import os
import socket
from typing import Any

from ._core import UltraSpineError

#: How to get Ray (the message of :class:`RayUnavailableError`).
INSTALL_HINT = "pip install ultraspine[ray]  (in a checkout: pip install -r requirements/ray.txt)"


class RayUnavailableError(UltraSpineError, ImportError):
    """Ray or RLlib cannot be imported."""


class RayConnectionError(UltraSpineError, ConnectionError):
    """The Ray cluster given by ``--ray-address`` (or ``RAY_ADDRESS``) cannot be reached."""


def require_ray():
    """The ``ray`` module with RLlib importable, or :class:`RayUnavailableError`."""
    try:
        import ray
        import ray.rllib  # noqa: F401
    except ImportError as e:
        raise RayUnavailableError(f"Ray/RLlib is not installed ({e}): {INSTALL_HINT}") from e
    return ray


# --- connecting to Ray --------------------------------------------------------------------


def _host_port(address: str) -> tuple[str, int] | None:
    """(host, port) of a concrete address (``host:port``, ``ray://host:port``), else None."""
    rest = address.split("://", 1)[1] if "://" in address else address
    host, sep, port = rest.rpartition(":")
    if not sep or not port.isdigit():
        return None
    return host.strip("[]") or "127.0.0.1", int(port)


def connect(address: str | None = None, timeout_s: float = 5.0) -> bool:
    """Start or join Ray. ``address``: ``None`` (Ray's default: ``RAY_ADDRESS``, else a
    cluster started on this machine by ``ray start``, else a new local instance), ``"local"``
    (always a new local instance), ``"auto"`` (an existing cluster, error if none),
    ``"host:port"`` or ``"ray://host:port"``.

    Returns True if this call initialised Ray (the caller then calls ``ray.shutdown()``),
    False if Ray was already initialised in this process (it is left as it is). A concrete
    address is probed over TCP first (``timeout_s``), since ``ray.init`` retries an
    unreachable one for minutes."""
    ray = require_ray()
    if ray.is_initialized():
        return False
    target = address if address else os.environ.get("RAY_ADDRESS") or None
    hint = "start one with `ray start --head`, or omit --ray-address to run on a local Ray instance"
    if target not in (None, "local", "auto"):
        hp = _host_port(target)
        if hp is None:
            raise RayConnectionError(
                f"cannot parse the Ray address {target!r} (expected host:port, ray://host:port, auto or local)"
            )
        try:
            socket.create_connection(hp, timeout=timeout_s).close()
        except OSError as e:
            raise RayConnectionError(f"cannot reach the Ray cluster at {target} ({e}); {hint}") from e
    kwargs: dict[str, Any] = {"address": address} if address else {}
    if target in (None, "local"):
        kwargs["include_dashboard"] = False
    try:
        ray.init(**kwargs)
    except ConnectionError as e:
        raise RayConnectionError(f"cannot connect to a Ray cluster at {target} ({e}); {hint}") from e
    return True


__all__ = ["INSTALL_HINT", "RayUnavailableError", "RayConnectionError", "require_ray", "connect"]
