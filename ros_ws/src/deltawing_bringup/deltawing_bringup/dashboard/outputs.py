"""Where a dashboard recording goes: an .rrd file, a gRPC server with the web viewer, a native viewer.

All sinks get the blueprint. --serve hosts rerun's gRPC server in this process (late viewers get the
buffered data, up to server_memory_limit) and the web viewer, connected to that server; --spawn
starts the native viewer (needs a display) and streams to it.

Both servers bind ``Outputs.bind``: 127.0.0.1 unless an explicit address is given (a lab-network
address, or 0.0.0.0 for every interface). rerun's own ``serve_web_viewer`` always listens on
0.0.0.0, so the web viewer is the rerun CLI (``rerun --serve-web --bind ADDR URL``: static files
only, no second gRPC server) in a child process that dies with this one. A port that is taken is
replaced by a free one (``Opened.notes`` says so) and ``Opened.urls`` are the URLs really served:
the web viewer's port is the one the rerun CLI reports it listens on.
"""
from __future__ import annotations

import ctypes
import os
import re
import signal
import socket
import subprocess
import threading
import time
from dataclasses import dataclass, field
from urllib.parse import quote

import rerun as rr
from deltawing_contract.cli_types import OptionError, bind_address

from .blueprint import blueprint

APPLICATION_ID = 'deltawing-rig'
LOOPBACK = '127.0.0.1'
WILDCARDS = ('0.0.0.0', '::')
#: How long the web viewer process may take to say where it listens.
WEB_START_S = 20.0


@dataclass
class Outputs:
    save: str | None = None
    serve: bool = False
    spawn: bool = False
    grpc_port: int = 9876
    web_port: int = 9090
    spawn_port: int = 9877
    server_memory_limit: str = '2GiB'
    bind: str = LOOPBACK

    def any(self):
        return bool(self.save or self.serve or self.spawn)


@dataclass
class Opened:
    recording: rr.RecordingStream
    urls: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)    # e.g. a taken port replaced by a free one
    processes: list = field(default_factory=list)

    def close(self):
        """Stop the web viewer process (it also dies with this process by itself)."""
        for p in self.processes:
            _stop(p)
        self.processes.clear()


def check_bind(addr: str) -> str:
    """The bind address if it is an IP address of this machine (or a wildcard); ValueError otherwise."""
    try:
        return bind_address(addr)
    except OptionError as exc:
        raise ValueError(f'bind address: {exc}') from None


def free_port(bind: str, port: int) -> int:
    """port if nothing listens on it at bind, else a free port the system picks."""
    family = socket.AF_INET6 if ':' in bind else socket.AF_INET
    for want in (port, 0):
        with socket.socket(family, socket.SOCK_STREAM) as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as a server binds: TIME_WAIT is no conflict
            try:
                s.bind((bind, want))
            except OSError:
                continue
            return s.getsockname()[1]
    raise OSError(f'no free port on {bind}')


def url_host(bind: str) -> str:
    """The host a client puts in a URL for a server bound to bind (a wildcard: this machine's address)."""
    if bind in WILDCARDS:   # the address of the default route (a UDP connect sends nothing), else the host name's
        for find in (lambda: _route_address(), lambda: socket.gethostbyname(socket.gethostname())):
            try:
                addr = find()
            except OSError:
                continue
            if not addr.startswith('127.') and addr != '0.0.0.0':
                return addr
        return LOOPBACK
    return f'[{bind}]' if ':' in bind else bind


def _route_address() -> str:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.connect(('10.255.255.255', 1))
        return s.getsockname()[0]


def grpc_url(host: str, port: int) -> str:
    return f'rerun+http://{host}:{port}/proxy'


def web_url(web_port: int, grpc: str, host: str = LOOPBACK) -> str:
    return f'http://{host}:{web_port}/?url={quote(grpc, safe="")}'


def open_recording(outputs: Outputs, exaggeration: float, recording_id: str | None = None) -> Opened:
    if not outputs.any():
        raise ValueError('no output: give --save FILE.rrd, --serve and/or --spawn')
    bind = check_bind(outputs.bind or LOOPBACK)
    host = url_host(bind)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
    opened = Opened(rec)
    sinks, urls = [], opened.urls
    if outputs.save:
        d = os.path.dirname(os.path.abspath(outputs.save))
        os.makedirs(d, exist_ok=True)
        sinks.append(rr.FileSink(outputs.save))
        urls['file'] = outputs.save
    if outputs.serve:
        port = _port(opened, 'gRPC', bind, outputs.grpc_port)
        sinks.append(rr.GrpcServerSink(bind, port, server_memory_limit=outputs.server_memory_limit))
        urls['grpc'] = grpc_url(host, port)
    if outputs.spawn:
        port = _port(opened, 'native viewer', bind, outputs.spawn_port)
        _popen([_rerun_exe(), '--bind', bind, '--port', str(port), '--expect-data-soon',
                '--server-memory-limit', outputs.server_memory_limit], detach=True)
        _wait_listening(host if bind not in WILDCARDS else LOOPBACK, port, 10.0, 'the native viewer')
        urls['viewer'] = grpc_url(host, port)
        sinks.append(rr.GrpcSink(urls['viewer']))
    rec.set_sinks(*sinks, default_blueprint=blueprint(exaggeration))
    if outputs.serve:
        _wait_listening(LOOPBACK if bind in WILDCARDS else bind, port_of(urls['grpc']), 10.0, 'the gRPC server')
        web_port = _port(opened, 'web viewer', bind, outputs.web_port)
        proc, web_port = _start_web_viewer(bind, web_port, urls['grpc'])
        opened.processes.append(proc)
        urls['web'] = web_url(web_port, urls['grpc'], host)
    return opened


def port_of(url: str) -> int:
    return int(re.search(r':(\d+)/', url + '/').group(1))


def _port(opened, what, bind, port):
    got = free_port(bind, port)
    if got != port:
        opened.notes.append(f'{what} port {port} on {bind} is taken: serving on {got}')
    return got


def _rerun_exe() -> str:
    import rerun_cli
    exe = os.path.join(os.path.dirname(rerun_cli.__file__), 'rerun')
    if not os.path.exists(exe):
        raise OSError(f'the rerun viewer executable is missing: {exe}')
    return exe


def _die_with_us():
    """preexec_fn: the child gets SIGKILL when this process (its forking thread) ends."""
    try:
        ctypes.CDLL(None).prctl(1, int(signal.SIGKILL), 0, 0, 0)   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _popen(cmd, detach=False):
    env = dict(os.environ, RUST_LOG=os.environ.get('RUST_LOG', 'info'), NO_COLOR='1')
    if detach:   # the native viewer is a window of its own: it stays when we stop
        return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True, env=env)
    return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, errors='replace', preexec_fn=_die_with_us, env=env)


_HOSTING = re.compile(r'Hosting a web-viewer at https?://\S+?:(\d+)')
_ANSI = re.compile(r'\x1b\[[0-9;]*m')


def _start_web_viewer(bind, port, grpc):
    """(process, port it serves on): the rerun CLI serving the web viewer only, on bind:port (or a
    free port when port turns out taken at start)."""
    last = ''
    for want in (port, 0):
        proc = _popen([_rerun_exe(), '--serve-web', '--bind', bind, '--web-viewer-port', str(want), grpc])
        lines, found = [], []

        def read(proc=proc, lines=lines, found=found):
            for line in proc.stdout:   # drained to the end: the child never blocks on a full pipe
                line = _ANSI.sub('', line)
                if not found:
                    lines.append(line.strip())
                    m = _HOSTING.search(line)
                    if m:
                        found.append(int(m.group(1)))
        threading.Thread(target=read, daemon=True).start()
        end = time.monotonic() + WEB_START_S
        while not found and proc.poll() is None and time.monotonic() < end:
            time.sleep(0.02)
        if found and proc.poll() is None:
            got = found[0]
            _wait_listening(LOOPBACK if bind in WILDCARDS else bind, got, 10.0, 'the web viewer')
            return proc, got
        _stop(proc)
        last = next((s for s in reversed(lines) if s), 'no output')
    raise OSError(f'the web viewer did not start on {bind}: {last}')


def _wait_listening(host, port, timeout_s, what):
    end = time.monotonic() + timeout_s
    while True:
        try:
            with socket.create_connection((host.strip('[]'), port), timeout=1.0):
                return
        except OSError:
            if time.monotonic() > end:
                raise OSError(f'{what} does not answer on {host}:{port}') from None
            time.sleep(0.05)


def _stop(proc):
    if proc.poll() is None:
        proc.kill()   # it serves static files only: nothing to finish (SIGTERM takes it ~10 s)
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        pass
