"""Call a rig service with a list of requests; print one JSON line per answer (accepted, reason, seconds).

argv: service type (pkg/srv/Name), service name, JSON list of request field dicts."""
import json
import sys
import time

import rclpy
from deltawing_contract.interfaces import message_class


def main():
    srv_type, name, requests = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    rclpy.init()
    node = rclpy.create_node('call_service')
    kind = message_class(srv_type)
    client = node.create_client(kind, name)
    if not client.wait_for_service(timeout_sec=30.0):
        print('service not available', file=sys.stderr)
        return 1
    for fields in requests:
        req = kind.Request()
        for k, v in fields.items():
            setattr(req, k, v)
        t0 = time.monotonic()
        future = client.call_async(req)
        rclpy.spin_until_future_complete(node, future, timeout_sec=30.0)
        r = future.result()
        print(json.dumps({'accepted': bool(r.accepted) if r else None, 'reason': r.reason if r else 'no answer',
                          'seconds': time.monotonic() - t0}), flush=True)
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
