"""Dashboard servers (issue 14, item 6), with real sockets: the gRPC server and the web viewer of
dashboard/outputs.py bind 127.0.0.1 unless told otherwise (not reachable on this machine's other
addresses), a taken port moves to a free one and is said, and the printed URLs are the ones that
answer. Each case starts the in-process gRPC server and the web viewer process (~1 s)."""
import re
import socket
import subprocess
import urllib.request
from urllib.parse import unquote

import pytest

from deltawing_bringup.dashboard.outputs import Outputs, open_recording, port_of


def non_loopback_ipv4():
    """An IPv4 address of this machine that is not 127.x (eth0 and the like), or None."""
    found = []
    try:
        out = subprocess.run(['ip', '-4', '-o', 'addr', 'show'], capture_output=True, text=True, timeout=10).stdout
        found = re.findall(r'inet (\d+\.\d+\.\d+\.\d+)/', out)
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        found.append(socket.gethostbyname(socket.gethostname()))
    except OSError:
        pass
    return next((a for a in found if not a.startswith('127.')), None)


def answers(host, port):
    try:
        with socket.create_connection((host, port), timeout=2.0):
            return True
    except OSError:
        return False


def taken_port():
    """A socket listening on a port of 127.0.0.1 (so the port is taken while it lives)."""
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    s.listen()
    return s


@pytest.fixture
def serve():
    opened = []

    def start(**kw):
        o = open_recording(Outputs(serve=True, **kw), 1.0)
        opened.append(o)
        return o
    yield start
    for o in opened:
        o.close()


def _get(url):
    with urllib.request.urlopen(url, timeout=10) as r:
        return r.status, r.read(2000).decode('utf-8', 'replace')


def test_not_reachable_on_a_non_loopback_address(serve):
    addr = non_loopback_ipv4()
    if addr is None:
        pytest.skip('this machine has no non-loopback IPv4 address to try the servers on')
    with taken_port() as a, taken_port() as b:   # free ports of our own choosing, released before the start
        grpc_port, web_port = a.getsockname()[1], b.getsockname()[1]
    o = serve(grpc_port=grpc_port, web_port=web_port)
    web, grpc = port_of(o.urls['web']), port_of(o.urls['grpc'])
    assert o.urls['web'].startswith('http://127.0.0.1:') and o.urls['grpc'].startswith('rerun+http://127.0.0.1:')
    assert answers('127.0.0.1', web) and answers('127.0.0.1', grpc)
    assert not answers(addr, web), f'the web viewer answers on {addr}:{web}'
    assert not answers(addr, grpc), f'the gRPC server answers on {addr}:{grpc}'
    status, body = _get(o.urls['web'])
    assert status == 200 and 'rerun' in body.lower()


def test_a_taken_port_moves_to_a_free_one_and_the_printed_url_answers(serve):
    with taken_port() as g, taken_port() as w:
        grpc_taken, web_taken = g.getsockname()[1], w.getsockname()[1]
        o = serve(grpc_port=grpc_taken, web_port=web_taken)
        web, grpc = port_of(o.urls['web']), port_of(o.urls['grpc'])
        assert web != web_taken and grpc != grpc_taken
        assert any(f'gRPC port {grpc_taken}' in n and f'serving on {grpc}' in n for n in o.notes), o.notes
        assert any(f'web viewer port {web_taken}' in n and f'serving on {web}' in n for n in o.notes), o.notes
        status, body = _get(o.urls['web'])         # the printed URL is the one that answers
        assert status == 200 and 'rerun' in body.lower()
        assert unquote(o.urls['web'].split('?url=', 1)[1]) == o.urls['grpc']   # the viewer is pointed at our server
        assert answers('127.0.0.1', grpc)


def test_an_explicit_bind_address_serves_there(serve):
    addr = non_loopback_ipv4()
    if addr is None:
        pytest.skip('this machine has no non-loopback IPv4 address to bind')
    o = serve(bind=addr)   # the default ports (moved if taken)
    web, grpc = port_of(o.urls['web']), port_of(o.urls['grpc'])
    assert o.urls['web'].startswith(f'http://{addr}:') and f'{addr}%3A{grpc}' in o.urls['web']
    assert answers(addr, web) and answers(addr, grpc)
    assert not answers('127.0.0.1', web)   # bound to that address only
    assert _get(o.urls['web'])[0] == 200


def test_a_bad_bind_address_is_refused():
    with pytest.raises(ValueError, match='not an address of this machine'):
        open_recording(Outputs(serve=True, bind='10.255.255.1'), 1.0)
