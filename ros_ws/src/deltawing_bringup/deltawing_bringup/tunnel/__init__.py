"""Real tunnel data in (no ROS): channel maps, the DAQ's UDP frame, stream assembly, calibration.

- ``units``        the units a channel of each role may be calibrated in, and their SI factors
- ``channel_map``  the channel map file (docs/tunnel.md): read strictly, calibration both ways
- ``frame``        the documented binary UDP frame of a DAQ block (encode / decode)
- ``assembler``    datagrams -> contiguous sample blocks: loss, duplicates, reordering, clock
- ``ldv``          a laser vibrometer channel -> VibrometerRecords through the vibrometer library
The nodes are ``ingest_node.py`` (tunnel -> rig topics) and ``daq_sim.py`` (the DAQ emulator).
"""
