"""Topic and service names of the rig graph and the QoS of each topic, as plain data (no ROS).

Every topic is reliable. ``latched`` = transient-local durability (a late reader still gets the
last ``depth`` messages); ``keep_all_readers``: readers keep every sample (a stream nothing may
drop), otherwise they keep the last ``depth``. ``qos.py`` turns a Topic into rclpy profiles; the
README's graph table is this file.
"""
from dataclasses import dataclass


@dataclass(frozen=True)
class Topic:
    name: str
    type: str                    # 'pkg/msg/Name'
    depth: int                   # publisher history depth (and readers' unless keep_all_readers)
    latched: bool = False        # transient-local
    keep_all_readers: bool = False


MSGS = 'delta_wing_msgs/msg/'

#: header.frame_id of every rig message: the tunnel frame (x streamwise from the apex, y spanwise from
#: the root, z = x cross y; REP-103 right-handed, SI).
FRAME_ID = 'tunnel'

GUST = Topic('/gust', MSGS + 'GustChunk', depth=1000, latched=True, keep_all_readers=True)
WING_STATE = Topic('/wing_state', MSGS + 'WingStateChunk', depth=1000, keep_all_readers=True)
MODE_SHAPES = Topic('/mode_shapes', MSGS + 'ModeShapes', depth=1, latched=True)
PLANT_PROGRESS = Topic('/plant/progress', MSGS + 'PlantProgress', depth=1, latched=True)
CLOCK = Topic('/clock', 'rosgraph_msgs/msg/Clock', depth=10)
VIBROMETER_RECORDS = Topic('/vibrometer/records', MSGS + 'VibrometerRecord', depth=1000, keep_all_readers=True)
VIBROMETER_RESULTS = Topic('/vibrometer/results', MSGS + 'ScanPointResult', depth=100, latched=True)
#: Tunnel ingest: calibrated DAQ channels other than the gust probe and the LDV, and what it lost.
TUNNEL_CHANNELS = Topic('/tunnel/channels', MSGS + 'ChannelChunk', depth=1000, keep_all_readers=True)
INGEST_STATS = Topic('/ingest/stats', MSGS + 'IngestStatus', depth=1, latched=True)
#: The digital twin (docs/twin.md): the follower plant and its vibrometer publish the rig's own topics
#: under this namespace (/model/wing_state, /model/mode_shapes, /model/vibrometer/records).
MODEL_NAMESPACE = '/model'


def in_namespace(topic: Topic, namespace: str) -> Topic:
    """The same topic (type, QoS) under a namespace ('' = itself): '/model' + '/wing_state'."""
    ns = namespace.rstrip('/')
    if ns and not ns.startswith('/'):
        ns = '/' + ns
    return Topic(ns + topic.name, topic.type, topic.depth, topic.latched, topic.keep_all_readers) if ns else topic


MODEL_WING_STATE = in_namespace(WING_STATE, MODEL_NAMESPACE)
MODEL_MODE_SHAPES = in_namespace(MODE_SHAPES, MODEL_NAMESPACE)
MODEL_RECORDS = in_namespace(VIBROMETER_RECORDS, MODEL_NAMESPACE)
#: Measured versus predicted, one per measured record; the flutter-margin monitor's estimates.
TWIN_RESIDUALS = Topic('/twin/residuals', MSGS + 'TwinResidual', depth=1000, keep_all_readers=True)
FLUTTER_MARGIN = Topic('/flutter_margin', MSGS + 'FlutterMargin', depth=100, latched=True)
STATUS_TYPE = MSGS + 'RigStatus'

#: Node name -> its RigStatus topic (latched, depth 1). The plant reports on /plant/status.
STATUS_TOPICS = {
    'gust_generator': '/gust_generator/status',
    'delta_wing_sim': '/plant/status',
    'vibrometer': '/vibrometer/status',
    'replay': '/replay/status',
    'rerun_bridge': '/rerun_bridge/status',
    'ingest': '/ingest/status',
    'daq_sim': '/daq_sim/status',
    'twin_residuals': '/twin/status',
    'flutter_monitor': '/flutter_margin/status',
}


#: The last name of every status topic (a dashboard finds the graph's status topics by it).
STATUS_SUFFIX = '/status'

#: ROS's own topics, never recorded unless named.
ROS_SYSTEM_TOPICS = ('/rosout', '/parameter_events')


def status_topic(node: str) -> Topic:
    return Topic(STATUS_TOPICS.get(node, f'/{node}{STATUS_SUFFIX}'), STATUS_TYPE, depth=1, latched=True)


#: Nodes that feed the graph: when all of a run's sources have exited, nothing else can happen.
SOURCE_NODES = ('gust_generator', 'delta_wing_sim', 'replay', 'ingest', 'daq_sim')

# Services (type, name).
SET_GUST = ('delta_wing_msgs/srv/SetGust', '/gust_generator/set_gust')
GENERATOR_SET_AIRSPEED = ('delta_wing_msgs/srv/SetAirspeed', '/gust_generator/set_airspeed')
RELEASE_HOLD = ('std_srvs/srv/Trigger', '/gust_generator/release_hold')
SET_AIRSPEED = ('delta_wing_msgs/srv/SetAirspeed', '/plant/set_airspeed')
SET_SCAN = ('delta_wing_msgs/srv/SetScan', '/vibrometer/set_scan')

#: The recorder's node name: the start gates wait for it by name (gate.StartGate.readers).
RECORDER_NODE = 'recorder'

#: The rig's data topics, for tools that list or check them.
DATA_TOPICS = (GUST, WING_STATE, MODE_SHAPES, PLANT_PROGRESS, CLOCK, VIBROMETER_RECORDS, VIBROMETER_RESULTS,
               TUNNEL_CHANNELS, INGEST_STATS, MODEL_WING_STATE, MODEL_MODE_SHAPES, MODEL_RECORDS, TWIN_RESIDUALS,
               FLUTTER_MARGIN)
#: The streams among them (keep-all readers: nothing may be dropped); the recorder audits them and
#: a source's start gate waits for its named readers on them.
STREAM_NAMES = frozenset(t.name for t in DATA_TOPICS if t.keep_all_readers)
