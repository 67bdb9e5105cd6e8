"""Run one node until shutdown: the ``main`` shared by the example nodes' console scripts."""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def spin_node(make_node: Callable[[], Node], name: str, args: list[str] | None = None) -> int:
    """Init rclpy, spin the node ``make_node`` builds until shutdown, clean up.

    Returns the exit status: 0 after Ctrl-C or an external shutdown, 2 when the node refuses
    its configuration (a ValueError, printed as one line ``name: error: ...``).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as err:
        print(f"{name}: error: {err}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
