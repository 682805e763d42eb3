"""The rig's graph contract, written once and imported by every node, the launcher and the tools.

ROS-free modules (libraries and the launcher's validation may import them):
- ``topics``      topic and service names, the QoS of each topic as plain data, node names
- ``status``      node states (RigStatus) and vibrometer record status, as IntEnums
- ``limits``      shared physical limits and the planform geometry of the brief
- ``parameters``  every node's parameters: name, type, default, range, unit, help
- ``stamps``      seconds <-> builtin_interfaces/Time (the message class is imported lazily)
- ``gate``        the start gate shared by the generator, the replay and the plant
- ``interfaces``  message class from a type name ('pkg/msg/Name')

ROS modules (nodes only):
- ``qos``         rclpy QoSProfiles built from ``topics``
- ``node``        ``run_node(NodeClass)`` and ``declare_parameters(node, name)``
"""
