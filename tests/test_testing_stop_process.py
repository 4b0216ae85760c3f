"""testing.stop_process: a stopped process's output, and where it hung when it does not exit."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

from multistring_sim.testing import stop_process

STUBBORN = textwrap.dedent('''
    import signal, sys, time
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    def stuck_in_here():
        while True:
            time.sleep(0.05)
    print('ready', flush=True)
    stuck_in_here()
''')
POLITE = textwrap.dedent('''
    import sys, time
    try:
        print('ready', flush=True)
        time.sleep(60)
    except KeyboardInterrupt:
        print('stopping', file=sys.stderr)
''')


def _start(code: str) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, '-c', code], env=dict(os.environ, PYTHONFAULTHANDLER='1'),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline() == 'ready\n'
    return proc


def test_a_process_that_stops_gives_its_output_and_is_not_hung():
    proc = _start(POLITE)
    out, err, hung = stop_process(proc, timeout_s=30.0)
    assert (hung, proc.returncode, err) == (False, 0, 'stopping\n') and out == ''


def test_a_process_that_ignores_the_stop_is_aborted_and_its_stack_names_where_it_hung():
    proc = _start(STUBBORN)
    _, err, hung = stop_process(proc, timeout_s=1.0)
    assert hung and proc.returncode == -6  # SIGABRT (faulthandler re-raises it)
    assert 'Fatal Python error: Aborted' in err and 'in stuck_in_here' in err, err
