"""Start a node on the transport the command line (or environment) selects, and stop it cleanly."""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Callable, Sequence
from typing import Any

from ..errors import BagError, ConfigError
from .args import RosArgs, parse_command_line, refuse_undeclared_parameters
from .node_api import Node, ParameterSpec, configure_logging, join_name

HELP_FLAGS = ('-h', '--help')


def create_node(args: RosArgs, default_name: str) -> Node:
    """The node ``default_name`` (or ``-r __node:=``) on the selected transport."""
    name = args.node_name or default_name
    namespace = args.namespace or '/'
    if args.transport == 'rclpy':
        try:
            from .transport_rclpy import RclpyNode
        except ImportError as exc:
            raise ConfigError('--transport', 'rclpy', f'dds here: rclpy does not import ({exc}); source a '
                              'ROS 2 Jazzy environment for rclpy') from None
        return RclpyNode(name, namespace, args)
    from .transport_dds import DdsNode
    overrides = args.parameter_overrides(join_name(namespace if namespace.startswith('/') else '/' + namespace,
                                                   name))
    return DdsNode(name, namespace, overrides, dict(args.remaps))


class _SpecCollector:
    """Stands in for a node while a ``declare(node)`` function declares its parameters: it only
    records them (defaults returned), so help is built from the one list the node declares."""

    def __init__(self) -> None:
        self.specs: list[ParameterSpec] = []

    def declare_parameter(self, name: str, default: Any, description: str = '', *,
                          range: tuple[float, float] | None = None,  # noqa: A002 - the ROS word
                          choices: Sequence[str] | None = None, exclusive_low: bool = False,
                          exclusive_high: bool = False, read_only: bool = False) -> Any:
        spec = ParameterSpec(name, default, description, range, tuple(choices) if choices is not None else None,
                             exclusive_low, exclusive_high, read_only)
        self.specs.append(spec)
        return spec.default


def parameters_help(executable: str, declare: Callable[[Any], object], summary: str = '') -> str:
    """``--help`` text: the command line, then each parameter ``declare(node)`` declares with its
    default, what is allowed and its description (the simulator's comes from its own schema)."""
    collector = _SpecCollector()
    declare(collector)
    lines = [f'usage: {executable} [--transport dds|rclpy] --ros-args [--params-file F] [-p name:=value ...] '
             '[-r __ns:=/ns] [-r __node:=name]']
    if summary:
        lines += ['', summary]
    lines += ['', 'parameters (default; allowed):']
    for spec in collector.specs:
        ro = ' [read-only after start]' if spec.read_only else ''
        lines.append(f'  {spec.name} = {spec.default!r}; {spec.allowed()}{ro}\n      {spec.description}')
    lines.append('  use_sim_time = False; a bool\n      Follow /clock.')
    lines += ['', 'Unknown parameters are refused (exit 2). --transport (or MULTISTRING_SIM_TRANSPORT) '
              'picks rclpy or Cyclone DDS; the default is rclpy when it imports.']
    return '\n'.join(lines)


def wants_help(argv: Sequence[str]) -> bool:
    """``-h``/``--help`` before ``--ros-args`` (rcl's own arguments follow it)."""
    head = list(argv)[:list(argv).index('--ros-args')] if '--ros-args' in argv else list(argv)
    return any(a in HELP_FLAGS for a in head)


def run(argv: Sequence[str] | None, default_name: str, build: Callable[[Node], object],
        help_text: Callable[[], str] | None = None) -> int:
    """``main()`` of a node: parse, create, ``build(node)``, spin until SIGINT/SIGTERM or external
    shutdown, destroy.

    * ``-h``/``--help`` prints ``help_text()`` and exits 0 before anything touches the network.
    * A ConfigError (bad parameter, params file, command line, an override no declared parameter
      takes) is printed with its key, value and what is allowed, and the exit code is 2; a BagError
      (an unreadable or unwritable bag) exits 1; a clean stop exits 0, or ``app.exit_code()`` where
      the app has one.
    * ``app.close()``, where the app has one, is called once on every way out.
    * When ``argv`` is None (the process's own command line) a second SIGINT during the stop (launch
      sends two, ~50 ms apart) is ignored: the node is already stopping, and Python would otherwise
      die of it while the interpreter finalises (exit 130 instead of the clean code).  SIGTERM
      still ends the process.
    """
    configure_logging()
    own_process = argv is None
    argv = list(sys.argv[1:] if argv is None else argv)
    node: Node | None = None
    app: object = None
    closed = False
    if help_text is not None and wants_help(argv):
        print(help_text())
        return 0
    try:
        args = parse_command_line(argv)
        node = create_node(args, default_name)
        app = build(node)
        refuse_undeclared_parameters(node, default_name)  # for an app that did not check itself
        node.spin()
        close = getattr(app, 'close', None)
        if close is not None:
            closed = True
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
        if own_process and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        close = getattr(app, 'close', None)  # an app holding a file (the recorder's bag) finishes it
        if close is not None and not closed:
            close()
        if node is not None:
            node.destroy()
