# Sourced by scripts/demo and scripts/test (bash): picks the Python environment both use, installs
# the package there (editable) with the extras asked for, and sets PY to its interpreter.
#
#   ensure_env EXTRAS        e.g. ensure_env dds   or   ensure_env test,sweep,dds
#
# Where it installs:
# * Inside a sourced ROS 2 environment with a virtual environment active (ROS_DISTRO and VIRTUAL_ENV
#   set, e.g. /opt/ros/jazzy-venv after `source /opt/ros/jazzy/env.sh`): into that active environment,
#   the one rclpy and the compiled message packages were built for, keeping its pins
#   (`pip install -c $VIRTUAL_ENV/constraints.txt` when that file exists; numpy stays 1.26 there).
# * Inside a sourced ROS 2 environment without an active virtual environment (ROS from Debian or
#   Ubuntu packages on the system Python): a project environment `.venv-ros-$ROS_DISTRO/` made with
#   `--system-site-packages`, so that the system's rclpy dependencies stay visible (rclpy itself comes
#   through ROS's PYTHONPATH), with numpy held at the system's version.
# * Otherwise: a project environment `.venv/` in the repository, made from the `python3` on PATH
#   (>= 3.11). Nothing is installed into the system's Python (PEP 668 refuses it anyway).
# `MULTISTRING_SIM_VENV=DIR` chooses another project environment directory, `MULTISTRING_SIM_PYTHON=EXE`
# the Python it is made from (default: python3 on PATH) and `MULTISTRING_SIM_CONSTRAINTS=FILE` pip
# constraints for the install (scripts/test_jazzy_pins: the versions of a ROS 2 Jazzy machine).
#
# Running again is fast: pip runs only when setup.py or pyproject.toml is newer than the install stamp
# (a file in the environment named after the extras and this checkout).

_msim_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

_msim_say() { printf 'multistring_sim: %s\n' "$*" >&2; }

_msim_make_venv() {  # DIR [venv options...]
    local dir=$1; shift
    local base
    base="$(command -v "${MULTISTRING_SIM_PYTHON:-python3}" || true)"
    if [ -z "$base" ]; then
        _msim_say "no ${MULTISTRING_SIM_PYTHON:-python3} on PATH: install Python >= 3.11 (Debian/Ubuntu: apt-get install python3 python3-venv)"
        return 1
    fi
    local version
    if ! version="$("$base" -c 'import platform; print(platform.python_version())' 2>&1)"; then
        _msim_say "$base does not run (it said: ${version//$'\n'/ }): give a Python >= 3.11 that runs"
        return 1
    fi
    if ! "$base" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
        _msim_say "$base is Python $version; multistring_sim needs >= 3.11"
        return 1
    fi
    if ! "$base" -c 'import ensurepip, venv' 2>/dev/null; then
        # Debian and Ubuntu ship venv's pip bootstrap (ensurepip) in a separate package.
        if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
            _msim_say "python3 -m venv needs Debian's python3-venv: installing it (apt-get install -y python3-venv)"
            DEBIAN_FRONTEND=noninteractive apt-get install -y -q python3-venv >/dev/null \
                || { DEBIAN_FRONTEND=noninteractive apt-get update -q >/dev/null \
                     && DEBIAN_FRONTEND=noninteractive apt-get install -y -q python3-venv >/dev/null; } \
                || { _msim_say "apt-get install python3-venv failed; install it and run again"; return 1; }
        else
            _msim_say "python3 -m venv needs the python3-venv package: run 'apt-get install python3-venv' as root, then run this again"
            return 1
        fi
    fi
    _msim_say "creating the project environment $dir (from $base)"
    [ -e "$dir" ] && set -- --clear "$@"  # a leftover without a working python (its base Python gone)
    "$base" -m venv "$@" "$dir" || { _msim_say "python3 -m venv $dir failed (see above)"; rm -rf "$dir"; return 1; }
}

ensure_env() {  # EXTRAS
    local extras=$1 venv constraints=() newer
    if [ -n "${ROS_DISTRO:-}" ] && [ -n "${VIRTUAL_ENV:-}" ]; then
        venv=$VIRTUAL_ENV
        [ -f "$venv/constraints.txt" ] && constraints=(-c "$venv/constraints.txt")
    elif [ -n "${ROS_DISTRO:-}" ]; then
        venv=${MULTISTRING_SIM_VENV:-$_msim_root/.venv-ros-$ROS_DISTRO}
        [ -x "$venv/bin/python" ] || _msim_make_venv "$venv" --system-site-packages || return 1
        local np
        np="$(python3 -c 'import numpy; print(numpy.__version__)' 2>/dev/null || true)"
        if [ -n "$np" ]; then
            printf 'numpy==%s\n' "$np" > "$venv/constraints-ros.txt"
            constraints=(-c "$venv/constraints-ros.txt")
        fi
    else
        venv=${MULTISTRING_SIM_VENV:-$_msim_root/.venv}
        [ -x "$venv/bin/python" ] || _msim_make_venv "$venv" || return 1
    fi
    PY=$venv/bin/python
    local stamp
    stamp="$venv/.multistring_sim-installed-$(printf '%s' "$_msim_root" | cksum | cut -d' ' -f1)-${extras//,/_}"
    newer=1
    if [ -f "$stamp" ] && [ "$stamp" -nt "$_msim_root/setup.py" ] && [ "$stamp" -nt "$_msim_root/pyproject.toml" ]; then
        newer=0
    fi
    if [ "$newer" = 1 ]; then
        [ -n "${MULTISTRING_SIM_CONSTRAINTS:-}" ] && constraints+=(-c "$MULTISTRING_SIM_CONSTRAINTS")
        # pyarrow >= 26 imports only beside numpy >= 2 and does not tell pip so: beside a numpy 1.x held
        # (ROS 2 Jazzy's 1.26) it is held below 26, or the sweep's results.parquet fails
        if [ "$("$PY" -c 'import numpy; print(numpy.__version__.split(".")[0])' 2>/dev/null || true)" = 1 ]; then
            printf 'pyarrow<26\n' > "$venv/constraints-numpy1.txt"
            constraints+=(-c "$venv/constraints-numpy1.txt")
        fi
        _msim_say "installing multistring_sim[$extras] into $venv (pip, a few minutes the first time)"
        local log="$venv/.multistring_sim-pip.log"
        if ! "$PY" -m pip install --quiet --disable-pip-version-check "${constraints[@]}" \
                -e "$_msim_root[$extras]" > "$log" 2>&1; then
            grep -v 'is ignored: it is neither a file nor a directory' "$log" >&2 || true
            _msim_say "pip install into $venv failed (above; the whole log is $log)"
            return 1
        fi
        touch "$stamp"
    fi
    export PATH="$venv/bin:$PATH"
}

no_node_tests() {  # the test files that start no node, transport, recorder, launch file or linter, a line each
    # (scripts/test_rounding and scripts/test_jazzy_pins rerun these: the nodes' physics is the same code,
    # their figures are compared loosely, and the linters hold this machine's ruff and mypy)
    ls "$_msim_root"/tests/test_*.py | sed "s|^$_msim_root/||" | grep -v -E \
        'test_(node|ros|logs|recorder|winch_node|launch|fuzz_cli|motion_player|demo|lint|testing|bag|cli|rclpy)'
}
