"""An independent CDR implementation (the rosbags package) decodes our bytes to the same values.

rosbags parses the installed .msg definitions itself and has its own pure-Python CDR codec, so
agreement checks both our interface definitions and rclpy's serialization against a second
implementation.
"""
import os

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from rigtest.msg_samples import MESSAGE_TYPES, all_samples, message_class, to_dict


def _msg_dir():
    from ament_index_python.packages import get_package_share_directory
    return os.path.join(get_package_share_directory('delta_wing_msgs'), 'msg')


@pytest.fixture(scope='module')
def typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for name in MESSAGE_TYPES:
        with open(os.path.join(_msg_dir(), f'{name}.msg')) as f:
            types.update(get_types_from_msg(f.read(), f'delta_wing_msgs/msg/{name}'))
    store.register(types)
    return store


def _plain(value):
    """rosbags dataclass -> nested dict / lists, dropping its constant attributes."""
    if hasattr(value, '__dataclass_fields__'):
        return {k: _plain(getattr(value, k)) for k in value.__dataclass_fields__ if k != '__msgtype__' and not k.isupper()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


@pytest.mark.parametrize('name', MESSAGE_TYPES)
def test_rosbags_decodes_rclpy_bytes(typestore, name):
    """Reference: rosbags' CDR decoder; all field values equal what was serialized."""
    msg = all_samples()[name]
    decoded = typestore.deserialize_cdr(bytes(serialize_message(msg)), f'delta_wing_msgs/msg/{name}')
    assert _plain(decoded) == to_dict(msg)


@pytest.mark.parametrize('name', MESSAGE_TYPES)
def test_rosbags_encodes_what_rclpy_decodes(typestore, name):
    """The other direction: bytes from rosbags' encoder decode in rclpy to the same values.

    (The bytes themselves may differ in alignment padding, whose content CDR leaves open.)
    """
    msg = all_samples()[name]
    rb = typestore.deserialize_cdr(bytes(serialize_message(msg)), f'delta_wing_msgs/msg/{name}')
    again = bytes(typestore.serialize_cdr(rb, f'delta_wing_msgs/msg/{name}'))
    assert len(again) == len(bytes(serialize_message(msg)))
    assert to_dict(deserialize_message(again, message_class(f'delta_wing_msgs/{name}'))) == to_dict(msg)



def test_twin_messages_with_nothing_in_their_arrays_read_back_with_rosbags(typestore):
    """Reference: rosbags' own CDR decoder. A residual of a pair not compared and a flutter-margin
    estimate before two airspeeds are in carry no spectra / no speeds; the publishers fill those
    float64[] with one NaN (deltawing_contract.stamps.float_array) so other tools read the bag (an
    empty float64[] before another field made rosbags fail: 'CDR message size mismatch')."""
    import math

    from delta_wing_msgs.msg import FlutterMargin, TwinResidual
    from deltawing_contract.stamps import float_array
    m = TwinResidual()
    for name in ('frequency_hz', 'measured_psd', 'model_psd', 'h1_measured_mag', 'h1_measured_phase_rad',
                 'h1_model_mag', 'h1_model_phase_rad', 'coherence_measured', 'coherence_model'):
        setattr(m, name, float_array([]))
    m.disagreement, m.bound, m.warning = 0.2, 0.05, True
    back = typestore.deserialize_cdr(bytes(serialize_message(m)), 'delta_wing_msgs/msg/TwinResidual')
    assert math.isnan(back.frequency_hz[0]) and back.bound == 0.05 and back.warning
    f = FlutterMargin()
    for name in ('frequency_hz', 'damping_ratio', 'frequency_std_hz', 'damping_ratio_std', 'speeds_used_mps',
                 'margins_used'):
        setattr(f, name, float_array([]))
    f.valid, f.reason = False, 'one airspeed so far'
    back = typestore.deserialize_cdr(bytes(serialize_message(f)), 'delta_wing_msgs/msg/FlutterMargin')
    assert back.reason == 'one airspeed so far' and len(back.speeds_used_mps) == 1
