"""Who is already on a ROS domain: a short-lived participant lists the nodes it discovers."""
import time

WAIT_S = 1.5   # Fast DDS on localhost: usually ~0.2 s, seen > 0.6 s on a loaded machine (a run joining later: supervisor.py)


def nodes_on_domain(domain_id: int, wait_s: float = WAIT_S) -> list:
    """Names of the nodes other processes run on domain_id (localhost discovery), [] if none."""
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(domain_id), signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = rclpy.create_node('rig_domain_probe', context=ctx, start_parameter_services=False)
        end = time.monotonic() + wait_s
        while True:
            names = sorted({f'{ns.rstrip("/")}/{n}' for n, ns in node.get_node_names_and_namespaces()
                            if n != 'rig_domain_probe'})
            if names or time.monotonic() > end:
                return names
            time.sleep(0.1)
    finally:
        if node is not None:
            node.destroy_node()
        ctx.try_shutdown()
