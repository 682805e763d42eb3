"""A DAQ program writing a CSV file as it samples (the growing file the ingest follows).

argv: path, channel map, synthetic spec, duration [s], block [samples], pause per block [s].
Writes a vendor header, then rows 't_s,<column>...' in blocks, flushing each, with a pause."""
import sys
import time

import numpy as np

from deltawing_bringup.tunnel import channel_map
from deltawing_bringup.tunnel.emulator import synthetic_signals, volts


def main():
    path, map_path, spec, duration, block, pause = sys.argv[1:7]
    cmap = channel_map.load(map_path)
    sig = synthetic_signals(spec)
    fs, n = cmap.daq['sample_rate_hz'], int(float(duration) * cmap.daq['sample_rate_hz'])
    cols = [c.column for c in cmap.channels]
    with open(path, 'w') as f:
        f.write('# DAQ export (vendor header line)\n# units: V\n' + ','.join(['t_s', *cols]) + '\n')
        f.flush()
        for k in range(0, n, int(block)):
            m = min(int(block), n - k)
            v = volts(cmap, sig, k, m)
            for j in range(m):
                f.write(','.join([f'{(k + j) / fs:.17g}', *(f'{v[j, c.index]:.17g}' for c in cmap.channels)]) + '\n')
            f.flush()
            time.sleep(float(pause))
    return 0


if __name__ == '__main__':
    sys.exit(main())
