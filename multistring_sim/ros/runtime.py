"""Start a node on the transport the command line (or environment) selects, and stop it cleanly."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

from ..errors import BagError, ConfigError
from .args import RosArgs, parse_command_line
from .node_api import Node, configure_logging, join_name


def create_node(args: RosArgs, default_name: str) -> Node:
    """The node ``default_name`` (or ``-r __node:=``) on the selected transport."""
    name = args.node_name or default_name
    namespace = args.namespace or '/'
    if args.transport == 'rclpy':
        from .transport_rclpy import RclpyNode
        return RclpyNode(name, namespace, args)
    from .transport_dds import DdsNode
    overrides = args.parameter_overrides(join_name(namespace if namespace.startswith('/') else '/' + namespace,
                                                   name))
    return DdsNode(name, namespace, overrides, dict(args.remaps))


def run(argv: Sequence[str] | None, default_name: str, build: Callable[[Node], object],
        help_text: Callable[[], str] | None = None) -> int:
    """``main()`` of a node: parse, create, ``build(node)``, spin until SIGINT/SIGTERM or external
    shutdown, destroy.  A ConfigError (bad parameter, params file, command line) is printed with
    its key, value and what is allowed, and the exit code is 2; a BagError (an unreadable or
    unwritable bag) exits 1; a clean stop exits 0, or ``app.exit_code()`` where the app has one.
    ``app.close()``, where the app has one, is called on every way out (it must be idempotent)."""
    configure_logging()
    argv = list(sys.argv[1:] if argv is None else argv)
    node: Node | None = None
    app: object = None
    try:
        args = parse_command_line(argv)
        if help_text is not None and ('-h' in args.other_args or '--help' in args.other_args):
            print(help_text())
            return 0
        node = create_node(args, default_name)
        app = build(node)
        node.spin()
        close = getattr(app, 'close', None)
        if close is not None:
            close()
        exit_code = getattr(app, 'exit_code', None)
        return int(exit_code()) if exit_code is not None else 0
    except ConfigError as exc:
        print(f'{default_name}: invalid configuration: {exc}', file=sys.stderr)
        return 2
    except BagError as exc:
        print(f'{default_name}: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 0
    finally:
        close = getattr(app, 'close', None)  # an app holding a file (the recorder's bag) finishes it
        if close is not None:
            close()
        if node is not None:
            node.destroy()
