"""Stands in for the plant: consumes /gust chunks, reports progress, and checks the generator.

argv: n_chunks window_samples bad_configs_json out_path. Receives n_chunks, publishing PlantProgress after
each; at chunk n_chunks // 2 sends every bad config to /gust_generator/set_gust. Writes JSON:
the most samples it ever saw beyond its reported progress, sequence gaps, the service answers,
and the received samples (as a list) for comparison with the library, to out_path.
"""
import json
import sys
import time

import numpy as np
import rclpy
from delta_wing_msgs.msg import GustChunk, PlantProgress
from delta_wing_msgs.srv import SetGust
from deltawing_contract import qos, topics


def main():
    n_chunks, window, bad_configs = int(sys.argv[1]), int(sys.argv[2]), json.loads(sys.argv[3])
    rclpy.init()
    node = rclpy.create_node('gust_consumer')
    # the plant's side of the contract (deltawing_contract.topics): progress latched, gust keep-all
    progress = node.create_publisher(PlantProgress, topics.PLANT_PROGRESS.name, qos.publisher(topics.PLANT_PROGRESS))
    client = node.create_client(SetGust, '/gust_generator/set_gust')
    state = {'consumed': 0, 'max_ahead': 0, 'seqs': [], 'firsts': [], 'samples': [], 'answers': [],
             'futures': []}

    def on_chunk(msg):
        end = msg.first_sample_index + len(msg.angle_rad)
        state['max_ahead'] = max(state['max_ahead'], end - state['consumed'])
        state['seqs'].append(msg.sequence)
        state.setdefault('recv', []).append(time.monotonic())
        state['firsts'].append(msg.first_sample_index)
        state['samples'].extend(msg.angle_rad)
        state['consumed'] = end          # "step the plant" through this chunk
        report = PlantProgress()
        report.next_gust_sample_index = end
        report.last_gust_sequence = msg.sequence
        progress.publish(report)
        if len(state['seqs']) == n_chunks // 2:
            for cfg in bad_configs:
                state['futures'].append(client.call_async(SetGust.Request(config_yaml=cfg)))

    node.create_subscription(GustChunk, topics.GUST.name, on_chunk, qos.subscription(topics.GUST))
    t0 = time.monotonic()
    while (len(state['seqs']) < n_chunks or not all(f.done() for f in state['futures'])) \
            and time.monotonic() - t0 < 240:
        rclpy.spin_once(node, timeout_sec=0.05)
    seqs = state['seqs']
    out = {'n': len(seqs), 'max_ahead': state['max_ahead'], 'window': window,
           'gaps': [(a, b) for a, b in zip(seqs, seqs[1:]) if b != a + 1],
           'index_gaps': sum(1 for a, b in zip(state['firsts'], state['firsts'][1:]) if b <= a),
           'answers': [(f.result().accepted, f.result().reason) for f in state['futures'] if f.done()],
           'samples': np.asarray(state['samples']).tolist(), 'seconds': time.monotonic() - t0,
           'receive_times': state.get('recv', []), 'first_indices': state['firsts']}
    with open(sys.argv[4], 'w') as f:
        json.dump(out, f)
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
