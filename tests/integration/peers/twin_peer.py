"""A DDS peer of the twin_residuals test. `pub`: once the node and the watcher are matched,
publishes rigtest.twin_records.pairs() (measured on /vibrometer/records, predicted on
/model/vibrometer/records). `watch OUT MAX_S`: records every TwinResidual and every /twin/status
change until the node reports IDLE with no records left to pair (or MAX_S), then writes OUT (JSON)."""
import json
import sys
import time

import rclpy
from delta_wing_msgs.msg import RigStatus, TwinResidual, VibrometerRecord
from deltawing_contract import qos, topics
from rclpy.duration import Duration

from rigtest.peer import run_peer
from rigtest.twin_records import message, pairs


def publish(node, limit_s):
    pub_m = node.create_publisher(VibrometerRecord, topics.VIBROMETER_RECORDS.name,
                                  qos.publisher(topics.VIBROMETER_RECORDS))
    pub_p = node.create_publisher(VibrometerRecord, topics.MODEL_RECORDS.name, qos.publisher(topics.MODEL_RECORDS))
    end = time.monotonic() + limit_s
    while time.monotonic() < end and not (pub_m.get_subscription_count() and pub_p.get_subscription_count()
                                          and node.count_subscribers(topics.TWIN_RESIDUALS.name)
                                          and node.count_publishers(topics.TWIN_RESIDUALS.name)):
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)   # the node's residual writer and the watcher's reader: let their match complete
    for measured, model in pairs():
        pub_m.publish(message(measured))
        if model is not None:
            pub_p.publish(message(model))
    for pub in (pub_m, pub_p):
        pub.wait_for_all_acked(Duration(seconds=5.0))
    print('published', flush=True)
    return 0


def watch(node, out, limit_s):
    got = {'residuals': [], 'statuses': []}

    scalars = ('sequence', 'measured_sequence', 'model_sequence', 'scan_point_id', 'first_sample_index',
               'n_samples', 'measured_rms_mps', 'model_rms_mps', 'rms_ratio', 'residual_rms_mps', 'disagreement',
               'bound', 'warning')
    arrays = ('frequency_hz', 'measured_psd', 'model_psd', 'h1_measured_mag', 'h1_model_mag',
              'h1_measured_phase_rad', 'h1_model_phase_rad', 'coherence_measured', 'coherence_model')

    def on_residual(m):
        r = {k: getattr(m, k) for k in scalars}   # json writes NaN as NaN
        r.update({k: [float(x) for x in getattr(m, k)] for k in arrays})
        got['residuals'].append(r)

    def on_status(m):
        if not got['statuses'] or (got['statuses'][-1]['state'], got['statuses'][-1]['reason']) != (m.state, m.reason):
            got['statuses'].append({'state': int(m.state), 'reason': m.reason, 'sim_time_s': m.sim_time_s})

    node.create_subscription(TwinResidual, topics.TWIN_RESIDUALS.name, on_residual,
                             qos.subscription(topics.TWIN_RESIDUALS))
    status = topics.status_topic('twin_residuals')
    node.create_subscription(RigStatus, status.name, on_status, qos.subscription(status, depth=20))
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
        last = got['statuses'][-1] if got['statuses'] else None
        # the end of the run: IDLE after records ('no records for ...'), not the IDLE before them
        # ('waiting for records'), which may still be the last status seen when the first residual comes
        if got['residuals'] and last and last['state'] == RigStatus.STATE_IDLE and last['reason'].startswith('no records'):
            break
    with open(out, 'w') as f:
        json.dump(got, f)
    return 0


def main():
    role = sys.argv[1]
    if role == 'pub':
        return run_peer(f'twin_peer_{role}', lambda node: publish(node, float(sys.argv[2])))
    return run_peer(f'twin_peer_{role}', lambda node: watch(node, sys.argv[2], float(sys.argv[3])))


if __name__ == '__main__':
    sys.exit(main())
