"""The nodes' SIGINT / SIGTERM handler may run inside any code of the main thread, itself included.

Python runs a signal's handler in the main thread between two bytecodes -- also inside the previous
signal's handler when a second signal arrives before that one returned (launch sends two SIGINTs
~50 ms apart; on a loaded machine the first handler can still be running).  The handler used to call
``threading.Event.set``, whose ``with self._cond`` takes a plain Lock: interrupted inside that section,
the second call waited for its own thread forever, and the process hung on Ctrl-C (a recorder seen once
in CI not exiting within 30 s of two SIGINTs; cpython gh-126434 is the same class).  Here the handler
is made to run exactly there: the lock the old handler took is held when the signal is delivered.
Each case runs in its own process (a deadlock would otherwise hang the test run): it must stop, not hang.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

SCRIPT = textwrap.dedent('''
    import os, signal, sys
    transport, sig = sys.argv[1], getattr(signal, sys.argv[2])
    if transport == 'memory':
        from multistring_sim.ros.memory_transport import MemoryNode
        node = MemoryNode('stop_test')
    else:  # as the executables make theirs
        from multistring_sim.ros.args import parse_command_line
        from multistring_sim.ros.runtime import create_node
        node = create_node(parse_command_line(['--transport', transport]), 'stop_test')
    node._install_stop_handlers()  # what spin() installs
    assert signal.getsignal(signal.SIGINT) == node._on_stop_signal
    with node._shutdown._cond:  # the lock Event.set holds: as if inside the first handler's set()
        os.kill(os.getpid(), sig)  # delivered to this (main) thread: its handler runs before the next line
        inside = not node.ok()
    os.kill(os.getpid(), sig)  # and once more outside: still stopped, nothing raised
    print('stopped inside the lock:', inside, '| after:', not node.ok(), flush=True)
    node.request_shutdown()  # the thread-safe way, for other threads: still works after a signal
    node.destroy()
''')


@pytest.mark.parametrize('transport', ['memory', 'dds', 'rclpy'])
@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_a_stop_signal_inside_the_shutdown_events_lock_stops_the_node_and_does_not_hang(transport, sig,
                                                                                      dds_domain_id):
    if transport == 'dds':
        pytest.importorskip('cyclonedds', reason='the DDS transport needs the cyclonedds package')
    if transport == 'rclpy':
        pytest.importorskip('rclpy', reason='the rclpy transport needs a sourced ROS 2 Jazzy environment')
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get('PYTHONPATH', ''),
               ROS_DOMAIN_ID=str(dds_domain_id), MULTISTRING_SIM_DDS_LOOPBACK='1')
    try:
        r = subprocess.run([sys.executable, '-c', SCRIPT, transport, sig], env=env, capture_output=True,
                           text=True, timeout=60)
    except subprocess.TimeoutExpired as exc:
        raise AssertionError(f'{sig} inside the shutdown event\'s lock hung the {transport} node '
                             f'(stderr: {exc.stderr!r})') from None
    assert r.returncode == 0, r.stderr
    assert 'stopped inside the lock: True | after: True' in r.stdout, r.stdout + r.stderr
