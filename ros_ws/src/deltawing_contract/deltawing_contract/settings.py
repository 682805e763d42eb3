"""Strict settings files: one loader for every YAML file of the rig (no ROS).

A ``Schema`` names every key a file may hold; each key is a ``Field`` (type, range, choices,
default) or a nested ``Schema`` (a section). ``load_yaml_strict(path, schema)`` parses the file with
``yaml.compose`` so that every refusal names the file, the line and the key::

    plant.yaml:7: plant.rom_mode: unknown key (did you mean 'rom_modes'?); known: air_density_kg_m3, ...

Refused, each as a ``SettingsError`` (a ValueError; str() is that one line): bad YAML, a duplicated
key (PyYAML would silently keep the last), an unknown key, a missing required key, a wrong type, a
value out of range or not among the choices, and what a cross-field check of the schema refuses.

Types: ``float`` takes an integer (``30`` -> 30.0) and an unquoted YAML 1.2 number that PyYAML's
YAML 1.1 reads as a string (``1e-10``, ``3.0e9``), but neither a boolean nor a string; ``int`` refuses 2.5 and booleans (2.0 is
taken as 2); ``bool`` refuses 1 and 'yes' given as a string; ``str`` refuses numbers; lists check
every element. ``optional=True`` lets a field be null (None).

Overlays: ``load_yaml_strict(defaults_path, schema, overlay=path)`` reads the shipped file in full
and then a partial file whose keys replace only those it names (nested sections merge key by key);
an error in the overlay names the overlay file.
"""
from __future__ import annotations

import difflib
import math
import os
import re
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Tuple, Union

import yaml

__all__ = ['SettingsError', 'Field', 'Schema', 'REQUIRED', 'Float', 'Int', 'Bool', 'Str', 'Choice',
           'FloatList', 'IntList', 'StrList', 'Any_', 'load_yaml_strict', 'load_text_strict',
           'check_mapping', 'defaults_of', 'grid_triple']


class SettingsError(ValueError):
    """A refused settings file; str() is one line ``file:line: key: reason``."""

    def __init__(self, source, line: Optional[int], key: Optional[str], reason: str):
        self.source = str(source)
        self.line = line
        self.key = key
        self.reason = reason
        where = f'{self.source}:{line}' if line else self.source
        super().__init__(f'{where}: {key}: {reason}' if key else f'{where}: {reason}')


class _Required:
    def __repr__(self):
        return 'REQUIRED'


#: Default of a field the file must give (no default).
REQUIRED = _Required()

_KINDS = ('float', 'int', 'bool', 'str', 'any')


@dataclass(frozen=True)
class Field:
    """One key: kind in float | int | bool | str | any, optionally a list of it (``list_of``).

    min / max bound the value (each element of a list), exclusive when ``min_exclusive`` /
    ``max_exclusive``; ``choices`` lists the allowed values; ``length`` fixes a list's length and
    ``min_length`` bounds it; ``check(value) -> reason or None`` adds a rule of its own. ``unit``
    and ``help`` describe the key (CLI help, documentation).
    """

    kind: str
    default: Any = REQUIRED
    optional: bool = False
    list_of: bool = False
    min: Optional[float] = None
    max: Optional[float] = None
    min_exclusive: bool = False
    max_exclusive: bool = False
    choices: Optional[Tuple[Any, ...]] = None
    length: Optional[int] = None
    min_length: int = 0
    check: Optional[Callable[[Any], Optional[str]]] = None
    unit: str = ''
    help: str = ''

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f'Field kind must be one of {_KINDS}, not {self.kind!r}')

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def describe(self) -> str:
        """The type in words, for messages: 'a number', 'a list of integers', ..."""
        one = {'float': 'number', 'int': 'integer', 'bool': 'boolean', 'str': 'string',
               'any': 'value'}[self.kind]
        text = f'a list of {one}s' if self.list_of else f'an {one}' if one[0] in 'aeiou' else f'a {one}'
        return text + (' or null' if self.optional else '')


def Float(default=REQUIRED, **kw) -> Field:
    return Field('float', default, **kw)


def Int(default=REQUIRED, **kw) -> Field:
    return Field('int', default, **kw)


def Bool(default=REQUIRED, **kw) -> Field:
    return Field('bool', default, **kw)


def Str(default=REQUIRED, **kw) -> Field:
    return Field('str', default, **kw)


def Choice(choices: Sequence, default=REQUIRED, **kw) -> Field:
    return Field('str', default, choices=tuple(choices), **kw)


def FloatList(default=REQUIRED, **kw) -> Field:
    return Field('float', default, list_of=True, **kw)


def IntList(default=REQUIRED, **kw) -> Field:
    return Field('int', default, list_of=True, **kw)


def StrList(default=REQUIRED, **kw) -> Field:
    return Field('str', default, list_of=True, **kw)


def Any_(default=REQUIRED, **kw) -> Field:
    return Field('any', default, **kw)


#: A cross-field rule: check(section values) -> None, or (key, reason) naming the key to blame.
Check = Callable[[dict], Optional[Tuple[str, str]]]


@dataclass(frozen=True)
class Schema:
    """A mapping of known keys: ``Field``s and nested ``Schema`` sections.

    ``checks`` are cross-field rules run on the section's final values (after overlays and
    defaults). ``optional`` lets a section be absent (its fields then take their defaults; an
    absent optional section with required fields is None; absent and not optional, refused).
    """

    fields: Mapping[str, Union[Field, 'Schema']]
    checks: Tuple[Check, ...] = ()
    optional: bool = False
    help: str = ''
    each: Optional['Schema'] = None   # a map of names the user chooses: every other key is read with it

    def spec(self, key):
        """The Field or Schema of a key (None: unknown)."""
        return self.fields.get(key, self.each)

    @property
    def required(self) -> bool:
        return not self.optional


# -- located values -----------------------------------------------------------------------------

@dataclass
class _Entry:
    """A value with where it was given (file, line); a section's value is a dict of _Entry."""

    value: Any
    source: str
    line: Optional[int]


def _node_line(node) -> int:
    return node.start_mark.line + 1


def _compose(text: str, source: str):
    """(root node, loader) of one YAML document; bad YAML refused with its line."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        reason = ' '.join(str(p) for p in (exc.context, exc.problem) if p)
        loader.dispose()
        raise SettingsError(source, mark.line + 1 if mark else None, None,
                            f'not valid YAML: {reason}') from None
    except yaml.YAMLError as exc:
        loader.dispose()
        raise SettingsError(source, None, None, f'not valid YAML: {exc}') from None
    return node, loader


def _construct(loader, node, source: str, key: str):
    try:
        return loader.construct_object(node, deep=True)
    except yaml.YAMLError as exc:
        raise SettingsError(source, _node_line(node), key, f'cannot read the value: {exc}') from None


def _fmt(value) -> str:
    if value is None:
        return 'null'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return repr(value)


#: YAML 1.2 numbers that YAML 1.1 (PyYAML) reads as strings when unquoted: 1e-10, 3.0e9, 1E5.
_YAML12_FLOAT = re.compile(r'^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$')


def _yaml12_number(node, value):
    """value, or the float an unquoted scalar means in YAML 1.2 (PyYAML's 1.1 reads 1e-10 as str)."""
    if (isinstance(value, str) and isinstance(node, yaml.ScalarNode) and node.style is None
            and _YAML12_FLOAT.match(value)):
        return float(value)
    return value


def _convert_one(f: Field, v, source, line, key):
    """One scalar value of kind f.kind, converted (int -> float) and range-checked."""
    if v is None:
        if f.optional:
            return None
        raise SettingsError(source, line, key, f'must be {f.describe()}, got null')
    kind = f.kind
    if kind == 'float':
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise SettingsError(source, line, key,
                                f'must be {f.describe()}, got {type(v).__name__} {_fmt(v)}')
        v = float(v)
        if not math.isfinite(v):
            raise SettingsError(source, line, key, f'must be finite, got {v!r}')
    elif kind == 'int':
        if isinstance(v, float) and math.isfinite(v) and v.is_integer():
            v = int(v)
        if isinstance(v, bool) or not isinstance(v, int):
            raise SettingsError(source, line, key,
                                f'must be {f.describe()}, got {type(v).__name__} {_fmt(v)}')
    elif kind == 'bool':
        if not isinstance(v, bool):
            raise SettingsError(source, line, key,
                                f'must be {f.describe()} (true or false), got {type(v).__name__} '
                                f'{_fmt(v)}')
    elif kind == 'str':
        if not isinstance(v, str):
            raise SettingsError(source, line, key,
                                f'must be {f.describe()}, got {type(v).__name__} {_fmt(v)}')
    if f.choices is not None and v not in f.choices:
        close = difflib.get_close_matches(str(v), [str(c) for c in f.choices], n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ''
        raise SettingsError(source, line, key, f'must be one of '
                            f"{', '.join(_fmt(c) for c in f.choices)}; got {_fmt(v)}{hint}")
    if kind in ('float', 'int'):
        if f.min is not None and (v <= f.min if f.min_exclusive else v < f.min):
            raise SettingsError(source, line, key, f"must be {'>' if f.min_exclusive else '>='} "
                                f'{f.min:g}{_unit(f)}, got {v!r}')
        if f.max is not None and (v >= f.max if f.max_exclusive else v > f.max):
            raise SettingsError(source, line, key, f"must be {'<' if f.max_exclusive else '<='} "
                                f'{f.max:g}{_unit(f)}, got {v!r}')
    return v


def _unit(f: Field) -> str:
    return f' {f.unit}' if f.unit else ''


def _convert(f: Field, node, value, source, key, loader=None):
    """The value of one field from its node (line numbers of list elements) or a plain value."""
    line = _node_line(node) if node is not None else None
    if f.kind == 'any' and not f.list_of:
        out = value
    elif f.list_of:
        if value is None and f.optional:
            return None
        if not isinstance(value, (list, tuple)):
            raise SettingsError(source, line, key,
                                f'must be {f.describe()}, got {type(value).__name__} {_fmt(value)}')
        items = node.value if isinstance(node, yaml.SequenceNode) else [None] * len(value)
        out = []
        for i, (v, n) in enumerate(zip(value, items)):
            if f.kind == 'float':
                v = _yaml12_number(n, v)
            out.append(_convert_one(_element_rule(f), v, source,
                                    _node_line(n) if n is not None else line, f'{key}[{i}]'))
        if f.length is not None and len(out) != f.length:
            raise SettingsError(source, line, key, f'must have {f.length} elements, got {len(out)}')
        if len(out) < f.min_length:
            raise SettingsError(source, line, key,
                                f'must have at least {f.min_length} elements, got {len(out)}')
    else:
        if f.kind == 'float':
            value = _yaml12_number(node, value)
        out = _convert_one(f, value, source, line, key)
    if f.check is not None and out is not None:
        reason = f.check(out)
        if reason:
            raise SettingsError(source, line, key, reason)
    return out


def _element_rule(f: Field) -> Field:
    """The element rule of a list field (elements are never null, no list-level check)."""
    return Field(f.kind, optional=False, min=f.min, max=f.max, min_exclusive=f.min_exclusive,
                 max_exclusive=f.max_exclusive, choices=f.choices, unit=f.unit)


def _unknown(key: str, known: Iterable[str]) -> str:
    known = sorted(known)
    close = difflib.get_close_matches(key, known, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ''
    return f"unknown key{hint}; known: {', '.join(known)}"


def _dotted(prefix: str, key: str) -> str:
    return f'{prefix}.{key}' if prefix else key


def _read_node(node, loader, schema: Schema, source: str, prefix: str) -> dict:
    """A mapping node -> {key: _Entry} with every key known and every value typed."""
    if not isinstance(node, yaml.MappingNode):
        what = 'a list' if isinstance(node, yaml.SequenceNode) else 'a single value'
        raise SettingsError(source, _node_line(node), prefix or None,
                            f'must be a mapping of keys (section), got {what}')
    out: dict = {}
    for key_node, value_node in node.value:
        if key_node.tag == 'tag:yaml.org,2002:merge':
            raise SettingsError(source, _node_line(key_node), prefix or None,
                                'YAML merge keys (<<) are not supported here; write the keys out')
        key = _construct(loader, key_node, source, prefix or '(key)')
        line = _node_line(key_node)
        if not isinstance(key, str):
            raise SettingsError(source, line, _dotted(prefix, str(key)),
                                f'a key must be a string, got {type(key).__name__} {_fmt(key)} '
                                '(YAML 1.1 reads on/off/yes/no as booleans: quote it)')
        name = _dotted(prefix, key)
        if key in out:
            raise SettingsError(source, line, name,
                                f'duplicated key (first given on line {out[key].line})')
        spec = schema.spec(key)
        if spec is None:
            raise SettingsError(source, line, name, _unknown(key, schema.fields))
        if isinstance(spec, Schema):
            if isinstance(value_node, yaml.ScalarNode) and value_node.tag == 'tag:yaml.org,2002:null':
                value = {}
            else:
                value = _read_node(value_node, loader, spec, source, name)
        else:
            raw = _construct(loader, value_node, source, name)
            value = _convert(spec, value_node, raw, source, name)
        out[key] = _Entry(value, source, line)
    return out


def _read_plain(data, schema: Schema, source: str, prefix: str) -> dict:
    """A plain mapping (no line numbers) -> {key: _Entry}, the same rules as a file."""
    if not isinstance(data, Mapping):
        raise SettingsError(source, None, prefix or None,
                            f'must be a mapping of keys (section), got {type(data).__name__}')
    out = {}
    for key, value in data.items():
        name = _dotted(prefix, str(key))
        if not isinstance(key, str):
            raise SettingsError(source, None, name, f'a key must be a string, got {key!r}')
        spec = schema.spec(key)
        if spec is None:
            raise SettingsError(source, None, name, _unknown(key, schema.fields))
        if isinstance(spec, Schema):
            out[key] = _Entry(_read_plain({} if value is None else value, spec, source, name),
                              source, None)
        else:
            out[key] = _Entry(_convert(spec, None, value, source, name), source, None)
    return out


def _merge(base: dict, over: dict) -> dict:
    """Overlay entries over base entries; sections merge key by key."""
    out = dict(base)
    for key, entry in over.items():
        if key in out and isinstance(out[key].value, dict) and isinstance(entry.value, dict):
            out[key] = _Entry(_merge(out[key].value, entry.value), entry.source, entry.line)
        else:
            out[key] = entry
    return out


def _finish(tree: dict, schema: Schema, source: str, line: Optional[int], prefix: str,
            partial: bool) -> dict:
    """Plain values: defaults filled in, required keys checked, cross-field checks run."""
    out = {}
    for key, spec in schema.fields.items():
        name = _dotted(prefix, key)
        entry = tree.get(key)
        if isinstance(spec, Schema):
            if entry is None:
                if partial:
                    continue
                if spec.required and _has_required(spec):
                    raise SettingsError(source, line, name, 'missing section')
                # an absent optional section: its defaults, or None when it has required keys
                out[key] = None if _has_required(spec) else _finish({}, spec, source, line, name, partial)
            else:
                out[key] = _finish(entry.value, spec, entry.source, entry.line, name, partial)
        elif entry is None:
            if partial:
                continue
            if spec.required:
                raise SettingsError(source, line, name, f'missing key ({spec.describe()})')
            out[key] = spec.default
        else:
            out[key] = entry.value
    if schema.each is not None:   # the named entries of a map
        for key, entry in tree.items():
            if key not in schema.fields:
                out[key] = _finish(entry.value, schema.each, entry.source, entry.line, _dotted(prefix, key), partial)
    if not partial:
        for check in schema.checks:
            bad = check(out)
            if bad:
                key, reason = bad
                entry = tree.get(key)
                raise SettingsError(entry.source if entry else source,
                                    entry.line if entry else line, _dotted(prefix, key), reason)
    return out


def _has_required(schema: Schema) -> bool:
    return any((isinstance(s, Schema) and _has_required(s)) or (isinstance(s, Field) and s.required)
               for s in schema.fields.values())


def _read_file(path, schema: Schema) -> dict:
    source = os.fspath(path)
    try:
        with open(path, encoding='utf-8') as fh:
            text = fh.read()
    except FileNotFoundError:
        raise SettingsError(source, None, None, 'no such file') from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SettingsError(source, None, None, f'cannot read: {exc}') from None
    return _read_text(text, schema, source)


def _read_text(text: str, schema: Schema, source: str) -> dict:
    node, loader = _compose(text, source)
    try:
        if node is None or (isinstance(node, yaml.ScalarNode)
                            and node.tag == 'tag:yaml.org,2002:null'):
            return {}
        return _read_node(node, loader, schema, source, '')
    finally:
        loader.dispose()


def load_yaml_strict(path, schema: Schema, overlay=None, partial: bool = False) -> dict:
    """The settings of ``path`` as plain nested dicts, every key known and every value checked.

    ``overlay``: a path (or a sequence of paths, applied in order) of partial files merged over
    ``path``: they replace only the keys they give. ``partial=True`` reads ``path`` itself as a
    partial file (no defaults filled in, no required keys, no cross-field checks).
    Raises SettingsError naming file, line and key.
    """
    tree = _read_file(path, schema)
    overlays = [] if overlay is None else [overlay] if isinstance(overlay, (str, os.PathLike)) \
        else list(overlay)
    for extra in overlays:
        tree = _merge(tree, _read_file(extra, schema))
    return _finish(tree, schema, os.fspath(path if not overlays else overlays[-1]), None, '',
                   partial)


def load_text_strict(text: str, schema: Schema, source: str = '<string>',
                     partial: bool = False, base: Optional[dict] = None) -> dict:
    """As load_yaml_strict for YAML text (e.g. a node parameter); ``base``: values it overlays."""
    tree = _read_text(text, schema, source)
    if base is not None:
        tree = _merge(_read_plain(base, schema, '<defaults>', ''), tree)
    return _finish(tree, schema, source, None, '', partial)


def check_mapping(data: Mapping, schema: Schema, source: str = '<settings>',
                  partial: bool = False, base: Optional[Mapping] = None) -> dict:
    """As load_yaml_strict for an already parsed mapping (no line numbers to give)."""
    tree = _read_plain(data, schema, source, '')
    if base is not None:
        tree = _merge(_read_plain(base, schema, '<defaults>', ''), tree)
    return _finish(tree, schema, source, None, '', partial)


def defaults_of(schema: Schema) -> dict:
    """The defaults of a schema as nested dicts (REQUIRED where a key has none)."""
    return {k: defaults_of(s) if isinstance(s, Schema) else s.default
            for k, s in schema.fields.items()}


def grid_triple(value) -> Optional[str]:
    """Check of a [start, stop, step] grid: step > 0 and stop >= start (for Field.check)."""
    start, stop, step = value
    if not step > 0:
        return f'[start, stop, step]: step must be > 0, got {step!r}'
    if stop < start:
        return f'[start, stop, step]: stop must be >= start, got {start!r} -> {stop!r}'
    return None
