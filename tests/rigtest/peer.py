"""The frame of a DDS peer process of the graph tests: one node, its body, a clean end."""
import rclpy


def run_peer(name, body) -> int:
    """rclpy up, a node called name, body(node) -> exit code; Ctrl-C is a clean 0; always torn down."""
    rclpy.init()
    node = rclpy.create_node(name)
    try:
        return body(node)
    except KeyboardInterrupt:
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
