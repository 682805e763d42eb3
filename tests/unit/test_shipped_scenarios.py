"""Every shipped scenario file loads and names config files that exist."""
import glob
import os

import pytest
import yaml

from deltawing_bringup.launch.scenario import NODE_MODULES, load
from gust_generator.config import resolve as _config_path
from gust_generator.sources.factory import build_source

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = sorted(glob.glob(os.path.join(TOP, 'ros_ws', 'src', 'deltawing_bringup', 'scenarios', '*.yaml')))
PAPER = {'theory_20ms_harmonic', 'theory_20ms_sweep_up', 'theory_20ms_sweep_down', 'theory_44ms_harmonic',
         'theory_44ms_sweep_up', 'theory_44ms_sweep_down', 'tunnel_20ms_rsc_sweep', 'tunnel_44ms_rsc_sweep'}


def test_the_papers_scenarios_are_shipped():
    """Reference: issue 8 (theory cases at 20 and 44 m/s, harmonic and sweeps up/down; the tunnel
    experiment with the RSC generator at 20 and 44 m/s)."""
    names = {os.path.splitext(os.path.basename(p))[0] for p in SCENARIOS}
    assert PAPER <= names, sorted(PAPER - names)


@pytest.mark.parametrize('path', SCENARIOS, ids=os.path.basename)
def test_scenario_loads_and_names_existing_files(path):
    """Reference: launch.scenario.load (the launcher's own reader) and the config directories of
    the packages: each config_file a scenario names exists and builds a valid gust source; the
    plant's airspeed equals the generator's (one gust sample per dx/U step)."""
    sc = load(path)
    assert sc.nodes and all(n.module in NODE_MODULES.values() for n in sc.nodes)
    params = {n.name: n.parameters for n in sc.nodes}
    gust = params.get('gust_generator')
    if gust is not None:
        if 'config_file' in gust:
            cfg_path = _config_path(gust['config_file'])
            assert os.path.isfile(cfg_path), cfg_path
            with open(cfg_path) as f:
                cfg = yaml.safe_load(f)
        else:
            cfg = yaml.safe_load(gust['config_yaml'])
        build_source(cfg, gust.get('airspeed_mps', 20.0) / (0.381 / 15))
        if 'delta_wing_sim' in params:
            assert params['delta_wing_sim']['airspeed_mps'] == gust['airspeed_mps']
    for name, p in params.items():
        if p.get('config_file') and name != 'gust_generator':
            assert os.path.isfile(p['config_file']), (name, p['config_file'])
    if '44ms' in os.path.basename(path) and 'delta_wing_sim' in params:
        assert params['delta_wing_sim'].get('initial_w_over_h', 0) > 0   # LCO start disturbance


@pytest.mark.parametrize('path', SCENARIOS, ids=os.path.basename)
def test_scenario_passes_the_launchers_whole_validation(path, tmp_path):
    """Reference: launch/validate.py, what the launcher checks before it starts anything (every
    parameter against the contract's tables, config files loaded by the nodes' own code). The
    plant-less and tunnel-ingest profiles need a bag: one (a directory with an .mcap file, of which
    the launcher reads the magic bytes) is given as a user would with --set."""
    from deltawing_bringup.launch.validate import validate
    sc = load(path)
    from deltawing_bringup.bag.reader import MAGIC
    (tmp_path / 'bag_0.mcap').write_bytes(MAGIC)
    for n in sc.nodes:
        if n.name in ('replay', 'daq_sim'):
            n.parameters['bag'] = str(tmp_path)   # the profile's --set NODE.bag=BAG (a fresh clone has no out/)
    checked = validate(sc)
    assert set(checked) == {n.name for n in sc.nodes}
