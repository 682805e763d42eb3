"""Damaged bags (issue 14 item 4): the bad-bag part of the bad-input corpus.

Every case is a bag written with the project's BagWriter (rigtest.bad_bags) and then damaged:
torn at several points, one bit flipped mid-file (compressed chunk data, chunk record header
fields, a message index, the summary), metadata.yaml bad (missing, not YAML, empty, a key missing,
wrong counts), split bags with a file missing or damaged. For each: `bag info` exits 1 and names
the damage in one line per problem (stderr); `bag repair` keeps exactly the messages of the
chunks the damaged files still hold byte for byte (reference: rigtest.bad_bags.recoverable, the
mcap library's reader on the undamaged original), the repaired bag reads with rosbags, and the
holes stay named (`bag info` still exits 1 after repair when messages were lost, 0 when the damage
lost none); no traceback anywhere. Add a case: one row in CASES.
"""
import json
import os
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader

from deltawing_bringup import cli
from deltawing_bringup.bag.reader import bag_damage, scan_file

from rigtest import bad_bags as bb
from rigtest.plant_bag import write_plant_bag

N = 690


@pytest.fixture(scope='module')
def originals(tmp_path_factory):
    d = tmp_path_factory.mktemp('orig')
    one = bb.write_sample_bag(d / 'bag', N)
    split = bb.write_sample_bag(d / 'split', N, split_duration_s=2.0)
    assert len(bb.mcap_files(split)) >= 3
    assert len(bb.chunk_table(bb.mcap_files(one)[0])) >= 40
    return {'one': one, 'split': split}


def _f(bag, i=0):
    return bb.mcap_files(bag)[i]


def _size(bag, i=0):
    return os.path.getsize(_f(bag, i))


def _chunk(bag, k, i=0):
    """(offset, length, messages) of chunk k of file i ('mid' = the middle chunk)."""
    t = bb.chunk_table(_f(bag, i), count=False)
    return t[len(t) // 2] if k == 'mid' else t[k]


def _cut(frac):
    return lambda b: bb.truncate(_f(b), int(_size(b) * frac))


def _flip_in_chunk(k, where, bit=3, i=0):
    """where: offset inside the chunk record ('data' = the middle of its compressed data)."""
    def damage(b):
        off, length, _ = _chunk(b, k, i)
        bb.flip(_f(b, i), off + (length // 2 if where == 'data' else where), bit)
    return damage


def _both(*fns):
    def damage(b):
        for fn in fns:
            fn(b)
    return damage


def _write_meta(text):
    return lambda b: (Path(b) / 'metadata.yaml').write_text(text)


def _remove(i):
    return lambda b: os.remove(_f(b, i))


# (id, original, damage, text bag info must print, messages lost)
CASES = [
    ('torn_25pct', 'one', _cut(0.25), 'incomplete', True),
    ('torn_50pct', 'one', _cut(0.50), 'incomplete', True),
    ('torn_75pct', 'one', _cut(0.75), 'incomplete', True),
    ('torn_in_first_chunk', 'one', lambda b: bb.truncate(_f(b), _chunk(b, 0)[0] + 100), 'cut by the end of the file', True),
    ('torn_mid_chunk', 'one', lambda b: bb.truncate(_f(b), _chunk(b, 'mid')[0] + 300), 'chunk', True),
    ('torn_at_chunk_start', 'one', lambda b: bb.truncate(_f(b), _chunk(b, 'mid')[0]), 'writer did not finish', True),
    ('torn_in_summary', 'one', lambda b: bb.truncate(_f(b), _size(b) - 40), 'incomplete', False),
    ('flip_chunk_data_mid', 'one', _flip_in_chunk('mid', 'data'), 'CRC mismatch', True),
    ('flip_chunk_data_first', 'one', _flip_in_chunk(0, 'data'), 'chunk 0', True),
    ('flip_chunk_length', 'one', _flip_in_chunk('mid', 3), 'chunk', True),
    ('flip_chunk_opcode', 'one', _flip_in_chunk('mid', 0, bit=0), 'chunk header unreadable', True),
    ('flip_chunk_crc_field', 'one', _flip_in_chunk('mid', 9 + 24), 'CRC mismatch', True),
    ('flip_compression_name', 'one', _flip_in_chunk('mid', 9 + 33), 'chunk', True),
    ('flip_two_chunks', 'one', _both(_flip_in_chunk(3, 'data'), _flip_in_chunk(-4, 'data')), 'chunk', True),
    ('flip_message_index_length', 'one', lambda b: bb.flip(_f(b), sum(_chunk(b, 'mid')[:2]) + 4, 2),
     'damaged', False),
    ('flip_summary', 'one', lambda b: bb.flip(_f(b), bb.summary_start(_f(b)) + 60), 'summary', False),
    ('flip_then_torn', 'one', _both(_flip_in_chunk(5, 'data'), _cut(0.8)), 'CRC mismatch', True),
    ('metadata_missing', 'one', lambda b: os.remove(Path(b) / 'metadata.yaml'), 'metadata.yaml missing', False),
    ('metadata_not_yaml', 'one', _write_meta('rosbag2_bagfile_information: {version: [9\n  : :'), 'not YAML', False),
    ('metadata_empty', 'one', _write_meta(''), 'no rosbag2_bagfile_information', False),
    ('metadata_key_missing', 'one', lambda b: bb.edit_metadata(b, lambda i: i.pop('relative_file_paths')),
     'key relative_file_paths missing', False),
    ('metadata_wrong_total', 'one', lambda b: bb.edit_metadata(b, lambda i: i.update(message_count=N + 5)),
     f'message_count {N + 5}', False),
    ('metadata_wrong_topic_count', 'one',
     lambda b: bb.edit_metadata(b, lambda i: i['topics_with_message_count'][0].update(message_count=1)),
     'metadata.yaml says 1', False),
    ('metadata_wrong_file_count', 'one',
     lambda b: bb.edit_metadata(b, lambda i: i['files'][0].update(message_count=7)), 'metadata.yaml says 7', False),
    ('split_middle_file_missing', 'split', _remove(1), 'split_1.mcap: listed in metadata.yaml but missing', True),
    ('split_last_file_missing', 'split', _remove(-1), 'listed in metadata.yaml but missing', True),
    ('split_file_flipped', 'split', _flip_in_chunk('mid', 'data', i=1), 'split_1.mcap: chunk', True),
    ('split_file_torn', 'split', lambda b: bb.truncate(_f(b, 1), _size(b, 1) // 2), 'split_1.mcap: incomplete', True),
]


def _run(argv, capsys):
    code = cli.main(argv)
    out, err = capsys.readouterr()
    assert 'Traceback' not in out + err, (argv, out, err)
    return code, out, err


def _expected_kept(orig, bag):
    """Messages of the original chunks still byte-identical in the damaged bag's files."""
    total = 0
    for f in bb.mcap_files(orig):
        total += bb.recoverable(f, os.path.join(bag, os.path.basename(f)))
    return total


def _repaired_count(bag):
    """Messages in the repaired files by the mcap library's summary statistics, and by rosbags."""
    n = sum(bb.message_count(f) for f in bb.mcap_files(bag))
    with AnyReader([Path(bag)]) as reader:
        seqs = [(c.topic, reader.deserialize(raw, c.msgtype).sequence) for c, _, raw in reader.messages()]
    assert len(seqs) == n and len(set(seqs)) == n      # nothing duplicated
    return n


@pytest.mark.parametrize('case', CASES, ids=[c[0] for c in CASES])
def test_damaged_bag(case, originals, tmp_path, capsys):
    name, which, damage, expect, loses = case
    orig = originals[which]
    bag = bb.copy_bag(orig, tmp_path / name)
    damage(bag)
    kept_expected = _expected_kept(orig, bag)

    code, out, err = _run(['bag', 'info', bag], capsys)
    lines = [x for x in err.splitlines() if x]
    assert code == 1 and lines, (out, err)
    assert all(x.startswith('rig bag info: damaged: ') for x in lines), err
    assert any(expect in x for x in lines), (expect, err)
    assert 'DAMAGED' in out

    code, out, err = _run(['bag', 'repair', bag, '--json'], capsys)
    assert code == 0, err
    result = json.loads(out)
    assert result['messages'] == kept_expected
    assert result['complete'] is (not loses)
    if loses:
        assert result['gaps'] and all(g['messages_lost'] is None or g['messages_lost'] >= 0 for g in result['gaps'])
        assert result['messages_lost'] == N - kept_expected or result['unknown_losses']
    assert _repaired_count(bag) == kept_expected

    code, out, err = _run(['bag', 'info', bag], capsys)
    if loses:   # the holes stay named after repair
        assert code == 1 and 'repaired earlier' in err, (out, err)
    else:
        assert code == 0 and not err.strip(), err
        assert kept_expected == N


def test_mid_file_bit_flip_keeps_90_percent(originals, tmp_path, capsys):
    """The must-show: one bit flipped in the middle of the file costs its chunk only; the repair
    keeps every other message (>= 90 %, here all but one chunk's), names the chunk, its bytes,
    the messages lost and their log-time range, and does not call the bag complete."""
    bag = bb.copy_bag(originals['one'], tmp_path / 'flip')
    size = _size(bag)
    off, length, n_mid = next(c for c in bb.chunk_table(_f(bag)) if c[0] <= size // 2 < c[0] + c[1])
    bb.flip(_f(bag), size // 2, 5)
    code, out, err = _run(['bag', 'repair', bag], capsys)
    assert code == 0
    kept = _repaired_count(bag)
    assert kept == N - n_mid and kept >= 0.9 * N
    assert f'chunk ' in out and f'bytes {off}-{off + length}' in out and f'{n_mid} messages lost' in out
    assert 'log time' in out and 'NOT complete' in out
    meta = yaml.safe_load((Path(bag) / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    gaps = yaml.safe_load(meta['custom_data']['deltawing_rig_repair.gaps'])
    assert [(g['byte_start'], g['byte_end'], g['messages_lost']) for g in gaps] == [(off, off + length, n_mid)]
    assert os.path.exists(_f(bag) + '.damaged')
    code, out, err = _run(['bag', 'repair', bag], capsys)      # idempotent, the gap kept
    assert code == 0 and _repaired_count(bag) == kept and 'NOT complete' in out


def test_whole_bag_is_whole(originals, capsys):
    for which in ('one', 'split'):
        code, out, err = _run(['bag', 'info', originals[which]], capsys)
        assert code == 0 and not err.strip() and 'DAMAGED' not in out
        assert bag_damage(originals[which]) == []
        assert all(scan_file(f).complete for f in bb.mcap_files(originals[which]))


# --- report and compare on damaged bags --------------------------------------------------------
@pytest.fixture(scope='module')
def plant_bag(tmp_path_factory):
    d = tmp_path_factory.mktemp('plant')
    write_plant_bag(d / 'src', 20.0, nonlinear=False, duration_s=8.0)
    bag = bb.rechunk(d / 'src', d / 'bag', chunk_size=60_000)
    assert len(bb.chunk_table(_f(bag))) >= 10
    return bag


ANALYSED = [c for c in CASES if c[0] in ('torn_75pct', 'flip_chunk_data_mid', 'flip_chunk_opcode', 'metadata_missing',
                                         'metadata_wrong_total', 'metadata_not_yaml')]


@pytest.mark.parametrize('case', ANALYSED, ids=[c[0] for c in ANALYSED])
def test_report_and_compare_warn_and_record_the_damage(case, plant_bag, tmp_path, capsys):
    name, _, damage, expect, _ = case
    bag = bb.copy_bag(plant_bag, tmp_path / name)
    damage(bag)
    expected = bag_damage(bag)
    assert expected and any(expect in d for d in expected)

    out_dir = tmp_path / 'report'
    code, out, err = _run(['report', bag, '--out', str(out_dir)], capsys)
    assert code == 0, err
    warnings = [x for x in err.splitlines() if 'warning: ' in x]
    assert len(warnings) == len(expected) and all(d in w for d, w in zip(expected, warnings)), err
    summary = json.loads((out_dir / 'summary.json').read_text())
    assert summary['damage'] == expected and summary['complete'] is False

    cmp_dir = tmp_path / 'cmp'
    code, out, err = _run(['compare', plant_bag, bag, '--out', str(cmp_dir)], capsys)
    assert code == 0, err
    warnings = [x for x in err.splitlines() if 'warning: ' in x and 'damaged' in x]
    assert len(warnings) == len(expected) and all('B is damaged' in w for w in warnings), err
    metrics = json.loads((cmp_dir / 'metrics.json').read_text())
    assert metrics['damage'] == {'a': [], 'b': expected}


def test_report_of_whole_bag_has_no_warning(plant_bag, tmp_path, capsys):
    code, out, err = _run(['report', plant_bag, '--out', str(tmp_path / 'r')], capsys)
    assert code == 0 and 'warning' not in err
    assert json.loads((tmp_path / 'r' / 'summary.json').read_text())['damage'] == []


# --- not a bag at all is bad input (exit 2, one line) for every command; a damaged bag a verdict ---------
def _not_bags(tmp_path):
    text = tmp_path / 'notes.txt'
    text.write_text('not a bag\n')
    empty = tmp_path / 'empty'
    empty.mkdir()
    other = tmp_path / 'other'
    other.mkdir()
    (other / 'readme.txt').write_text('x')
    fake = tmp_path / 'fake'
    fake.mkdir()
    (fake / 'fake_0.mcap').write_bytes(b'PK\x03\x04 a zip, not MCAP')
    return {'text file': (str(text), 'not an MCAP file'), 'empty directory': (str(empty), 'no .mcap files'),
            'no .mcap files': (str(other), 'no .mcap files'), 'not MCAP magic': (str(fake), 'not an MCAP file')}


NOT_A_BAG_COMMANDS = [
    ['report', '{bag}', '--out', '{tmp}/r'], ['compare', '{bag}', '{bag}', '--out', '{tmp}/c'],
    ['export', '--uff', '{bag}', '{tmp}/o.uff'], ['modal', '{bag}'], ['bag2rrd', '{bag}', '{tmp}/o.rrd'],
    ['replay', '{bag}'], ['bag', 'info', '{bag}'], ['calibrate', '{bag}', '--params', 'damping_ratio'],
]


@pytest.mark.parametrize('kind', ['text file', 'empty directory', 'no .mcap files', 'not MCAP magic'])
def test_not_a_bag_is_refused_in_one_line_with_exit_2(kind, tmp_path, capsys):
    """Audit item 24: report, modal, compare, export, bag2rrd, replay, bag info gave rc 1 and
    calibrate, daq-sim rc 2 for the same garbage; now exit 2 everywhere (bag/reader.NotABag)."""
    bag, why = _not_bags(tmp_path)[kind]
    for argv in NOT_A_BAG_COMMANDS + ([['bag', 'repair', '{bag}']] if os.path.isdir(bag) else []):
        argv = [a.format(bag=bag, tmp=tmp_path) for a in argv]
        code, out, err = _run(argv, capsys)
        assert code == 2, (argv, code, err)
        assert len(err.splitlines()) == 1 and why in err and err.startswith(f'rig {argv[0]}'), (argv, err)
    assert not (tmp_path / 'r').exists() and not (tmp_path / 'o.rrd').exists()


def test_a_damaged_bag_stays_a_verdict_for_bag_info(originals, tmp_path, capsys):
    bag = bb.copy_bag(originals['one'], tmp_path / 'torn')
    bb.truncate(_f(bag), int(_size(bag) * 0.75))
    code, out, err = _run(['bag', 'info', bag], capsys)
    assert code == 1 and err


def test_report_checks_map_and_ods_hz_of_a_rig_bag(plant_bag, tmp_path, capsys):
    """Audit items 12, 13: a --map given is checked even for a rig bag; --ods-hz at or above the
    data's Nyquist frequency is refused in one line (after the bag is read), exit 2."""
    text = tmp_path / 'map.txt'
    text.write_text('just words\n')
    for bad in ('/nonexistent.yaml', str(text), str(tmp_path)):
        for argv in (['report', plant_bag, '--out', str(tmp_path / 'r'), '--map', bad],
                     ['compare', plant_bag, plant_bag, '--out', str(tmp_path / 'c'), '--map', bad],
                     ['export', '--uff', plant_bag, str(tmp_path / 'o.uff'), '--map', bad]):
            code, out, err = _run(argv, capsys)
            assert code == 2 and len(err.splitlines()) == 1 and '--map' in err, (argv, err)
    code, out, err = _run(['report', plant_bag, '--out', str(tmp_path / 'r'), '--ods-hz', '1e9'], capsys)
    assert code == 2 and len(err.splitlines()) == 1 and '--ods-hz' in err and 'Nyquist' in err, err
