"""Scenario files: which nodes run with which parameters, and a timeline of actions.

A scenario is YAML (no ROS needed to read it):

    name: tunnel-20ms-rsc-sweep            # required
    description: ...                       # optional
    pacing: batch                          # batch (as fast as possible) | live (wall clock)
    duration_s: 40                         # optional wall-clock limit of the whole run
    nodes:                                 # at least one; name -> settings
      gust_generator:
        parameters: {airspeed_mps: 20.0, config_file: rsc.yaml}
    timeline:                              # optional, in simulation time of the rig (batch: the
                                           # gust holds there, so an action lands at that sample)
      - {at_s: 5.0, action: set_gust, config: {mode: harmonic, frequency_hz: 12.0}}
      - {at_s: 34.0, action: stop}
    stop_when: end_of_stream               # or 'timeline' / 'duration'

Every error names the file, the line and the key (yaml.compose keeps the marks).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import yaml

#: Nodes the launcher knows: name -> Python module run as `python -m MODULE`.
NODE_MODULES = {
    'gust_generator': 'gust_generator.node',
    'delta_wing_sim': 'delta_wing_sim.node',
    'vibrometer': 'vibrometer.node',
    'rerun_bridge': 'deltawing_bringup.rerun_bridge',
    'replay': 'deltawing_bringup.replay',   # a bag in place of the plant (plant-less profile)
    'ingest': 'deltawing_bringup.ingest_node',   # real tunnel data in (docs/tunnel.md)
    'daq_sim': 'deltawing_bringup.daq_sim',      # the DAQ stream emulator (the tunnel, emulated)
    'twin_residuals': 'deltawing_bringup.twin_residuals_node',    # measured vs model (docs/twin.md)
    'flutter_monitor': 'deltawing_bringup.flutter_monitor_node',  # flutter margin from measured data
}
TOP_KEYS = {'name', 'description', 'pacing', 'duration_s', 'nodes', 'timeline', 'stop_when'}
NODE_KEYS = {'parameters', 'module', 'required'}
ACTIONS = {'set_gust': {'config'}, 'set_airspeed': {'airspeed_mps'}, 'set_scan': {'scan'},
           'stop': set()}
STOP_WHEN = {'end_of_stream', 'timeline', 'duration'}


class ScenarioError(ValueError):
    """A bad scenario file: the message names the file, line and key."""


@dataclass
class NodeSpec:
    name: str
    module: str
    parameters: dict = field(default_factory=dict)
    required: bool = True
    where: dict = field(default_factory=dict)   # parameter -> 'file:line' (or '--set') it was given at
    file_parameters: dict = field(default_factory=dict)   # the parameters as the file gives them (before --set)
    file_where: dict = field(default_factory=dict)        # parameter -> 'file:line' in the file
    module_where: str = ''                                # 'file:line' of module: (or of the node)


@dataclass
class Action:
    at_s: float
    action: str
    args: dict
    where: str = ''


@dataclass
class Scenario:
    name: str
    path: str
    nodes: list
    timeline: list
    pacing: str = 'batch'
    duration_s: float | None = None
    stop_when: str = 'end_of_stream'
    description: str = ''
    overrides: list = field(default_factory=list)   # (option as given, node, parameter, value) of each --set


def _plain(node):
    """yaml node -> Python value (with SafeLoader semantics)."""
    return yaml.safe_load(yaml.serialize(node))


def _err(path, node, msg):
    line = node.start_mark.line + 1 if node is not None else '?'
    return ScenarioError(f'{path}:{line}: {msg}')


def _no_duplicates(path, node, where='the scenario'):
    """Refuse a key given twice in any mapping of the document (PyYAML keeps the last silently),
    naming both lines."""
    if isinstance(node, yaml.MappingNode):
        seen = {}
        for k, v in node.value:
            key = _plain(k) if isinstance(k, yaml.ScalarNode) else None
            inner = where if key is None else key if where == 'the scenario' else f'{where}.{key}'
            if key is not None:
                if key in seen:
                    raise _err(path, k, f'{inner}: duplicate key {key!r} (first given on line {seen[key]})')
                seen[key] = k.start_mark.line + 1
            _no_duplicates(path, v, inner)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _no_duplicates(path, item, f'{where}[{i}]')


def _mapping(path, node, what):
    if not isinstance(node, yaml.MappingNode):
        raise _err(path, node, f'{what} must be a mapping')
    out = {}
    for k, v in node.value:
        key = _plain(k)
        if key in out:
            raise _err(path, k, f'duplicate key {key!r} in {what}')
        out[key] = (k, v)
    return out


def _number(path, node, key, minimum=None):
    value = _plain(node)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
        raise _err(path, node, f'{key} must be a number, got {value!r}')
    if minimum is not None and value < minimum:
        raise _err(path, node, f'{key} must be >= {minimum}, got {value}')
    return float(value)


def load(path) -> Scenario:
    """Read and validate a scenario file; raise ScenarioError naming key and line."""
    path = os.fspath(path)
    try:
        with open(path) as f:
            root = yaml.compose(f)
    except OSError as exc:
        raise ScenarioError(f'{path}: cannot read: {exc.strerror}') from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        line = mark.line + 1 if mark else '?'
        raise ScenarioError(f'{path}:{line}: not valid YAML: {getattr(exc, "problem", exc)}') from None
    if root is None:
        raise ScenarioError(f'{path}:1: empty scenario file')
    _no_duplicates(path, root)
    top = _mapping(path, root, 'the scenario')
    for key, (knode, _) in top.items():
        if key not in TOP_KEYS:
            raise _err(path, knode, f'unknown key {key!r} (known: {", ".join(sorted(TOP_KEYS))})')
    for key in ('name', 'nodes'):
        if key not in top:
            raise ScenarioError(f'{path}:1: missing required key {key!r}')
    name = _plain(top['name'][1])
    pacing = _plain(top['pacing'][1]) if 'pacing' in top else 'batch'
    if pacing not in ('batch', 'live'):
        raise _err(path, top['pacing'][1], f"pacing must be 'batch' or 'live', got {pacing!r}")
    duration = _number(path, top['duration_s'][1], 'duration_s', 0) if 'duration_s' in top else None
    stop_when = _plain(top['stop_when'][1]) if 'stop_when' in top else 'end_of_stream'
    if stop_when not in STOP_WHEN:
        raise _err(path, top['stop_when'][1], f'stop_when must be one of {sorted(STOP_WHEN)}, got {stop_when!r}')
    if stop_when == 'duration' and duration is None:
        raise _err(path, top['stop_when'][1], "stop_when 'duration' needs duration_s")

    nodes = []
    nodes_map = _mapping(path, top['nodes'][1], 'nodes')
    if not nodes_map:
        raise _err(path, top['nodes'][1], 'nodes must name at least one node')
    for nname, (knode, vnode) in nodes_map.items():
        settings = _mapping(path, vnode, f'node {nname!r}') if isinstance(vnode, yaml.MappingNode) or \
            _plain(vnode) is not None else {}
        for key, (sk, _) in settings.items():
            if key not in NODE_KEYS:
                raise _err(path, sk, f'unknown key {key!r} in node {nname!r} (known: {", ".join(sorted(NODE_KEYS))})')
        module = _plain(settings['module'][1]) if 'module' in settings else NODE_MODULES.get(nname)
        if module is None:
            raise _err(path, knode, f'unknown node {nname!r} (known: {", ".join(NODE_MODULES)}); '
                                    f'give module: to run another one')
        if not isinstance(module, str) or not module.strip():
            raise _err(path, settings['module'][1], f'nodes.{nname}.module: must be a Python module name '
                                                    f'(run as python -m MODULE), got {module!r}')
        params = _plain(settings['parameters'][1]) if 'parameters' in settings else {}
        if not isinstance(params, dict):
            raise _err(path, settings['parameters'][1], f'parameters of {nname!r} must be a mapping')
        required = _plain(settings['required'][1]) if 'required' in settings else True
        if not isinstance(required, bool):
            raise _err(path, settings['required'][1], f'nodes.{nname}.required: must be true or false, '
                                                      f'got {type(required).__name__} {required!r}')
        where = {'': f'{path}:{knode.start_mark.line + 1}'}
        if 'parameters' in settings and isinstance(settings['parameters'][1], yaml.MappingNode):
            where.update({_plain(k): f'{path}:{k.start_mark.line + 1}' for k, _ in settings['parameters'][1].value})
        module_where = f'{path}:{settings["module"][1].start_mark.line + 1}' if 'module' in settings else where['']
        nodes.append(NodeSpec(nname, module, params, required, where, file_parameters=dict(params),
                              file_where=dict(where), module_where=module_where))

    timeline = []
    if 'timeline' in top:
        tnode = top['timeline'][1]
        if not isinstance(tnode, yaml.SequenceNode):
            raise _err(path, tnode, 'timeline must be a list of actions')
        for item in tnode.value:
            entry = _mapping(path, item, 'a timeline entry')
            if 'at_s' not in entry or 'action' not in entry:
                raise _err(path, item, 'a timeline entry needs at_s and action')
            at = _number(path, entry['at_s'][1], 'at_s', 0)
            action = _plain(entry['action'][1])
            if action not in ACTIONS:
                raise _err(path, entry['action'][1], f'unknown action {action!r} (known: {", ".join(ACTIONS)})')
            args = {k: _plain(v) for k, (_, v) in entry.items() if k not in ('at_s', 'action')}
            missing = ACTIONS[action] - set(args)
            extra = set(args) - ACTIONS[action]
            if missing or extra:
                raise _err(path, item, f'action {action!r} takes {sorted(ACTIONS[action]) or "no arguments"}'
                                       f'{"; missing " + str(sorted(missing)) if missing else ""}'
                                       f'{"; unknown " + str(sorted(extra)) if extra else ""}')
            timeline.append(Action(at, action, args, f'{path}:{item.start_mark.line + 1}'))
    timeline.sort(key=lambda a: a.at_s)
    if stop_when == 'timeline' and not any(a.action == 'stop' for a in timeline):
        raise _err(path, top['stop_when'][1], "stop_when 'timeline' needs a stop action in the timeline")
    return Scenario(name=str(name), path=path, nodes=nodes, timeline=timeline, pacing=pacing,
                    duration_s=duration, stop_when=stop_when,
                    description=str(_plain(top['description'][1])) if 'description' in top else '')
