"""Run one node until shutdown: the ``main`` every console script of the package shares."""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def spin_node(
    make_node: Callable[[], Node],
    name: str,
    args: list[str] | None = None,
    *,
    refused: tuple[type[Exception], ...] = (ValueError,),
    describe: Callable[[Exception], str] = str,
) -> int:
    """Init rclpy, spin the node ``make_node`` builds until shutdown, clean up.

    Returns the exit status: 0 after Ctrl-C or an external shutdown, 2 when the node refuses
    its configuration (one of ``refused``, printed as one line ``name: error: ...`` with
    ``describe``).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # Ctrl-C can shut the context down while the executor takes a message; rclpy then
        # raises from the take ("Unable to convert call argument"). Only then is it noise.
        if rclpy.ok():
            raise
    except refused as err:
        print(f"{name}: error: {describe(err)}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
