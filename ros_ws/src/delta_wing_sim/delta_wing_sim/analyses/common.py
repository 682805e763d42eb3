"""Shared helpers of the plant analyses: ranges, settings, plant construction from CLI args, output.

Settings: every command-line default of the analyses comes from config/plant.yaml (``FromConfig``:
resolved when the command runs, from the ``--config`` file if one is given, else from the shipped
file; the help shows the shipped value and its key). ``--config FILE`` is read strictly (one line
``file:line: key: reason`` and exit 2 on an unknown key, a wrong type or a bad value): the keys it
gives replace the shipped file's, keys it leaves out keep the shipped values. ``--structure FILE``
is a structure.yaml in place of the shipped one (what ``rig modes --config`` reports).
"""
from __future__ import annotations

import argparse
import functools
import json
import re
import sys
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
from deltawing_contract import cli_types as T
from deltawing_contract.limits import BOX_LENGTH_M
from deltawing_contract.settings import Schema, SettingsError

from ..aero.loads import LOAD_POINTS
from ..plant import build_plant
from ..plant.config_schema import ANALYSES_SECTION, PLANT_YAML
from ..plant.plant import PlantConfig, RunResult, load_config


def analysis_defaults(config=None) -> dict:
    """The ``analyses`` section of config/plant.yaml (or of ``config`` over it), read strictly."""
    return load_config(config)["analyses"]


def parse_range(text: str) -> np.ndarray:
    """'START:STOP:STEP' (inclusive of STOP within half a step) or 'a,b,c'; a malformed range
    (START >= STOP, STEP <= 0, too many points, not numbers) is a ValueError of one line
    (deltawing_contract.cli_types.parse_range, the check the range options' type= runs)."""
    return np.asarray(T.parse_range(text), dtype=float)


def grid(triple) -> np.ndarray:
    a, b, s = triple
    return parse_range(f"{a}:{b}:{s}")


def range_text(triple) -> str:
    """[start, stop, step] as the START:STOP:STEP text the range options take."""
    return ":".join(f"{float(v):g}" for v in triple)


def list_text(values) -> str:
    """[a, b, c] as the 'a,b,c' text the list options take."""
    return ",".join(f"{float(v):g}" for v in values)


# -- defaults from plant.yaml ---------------------------------------------------------------------

def _field(key: str):
    spec: Schema = PLANT_YAML
    for part in key.split("."):
        spec = spec.fields[part]
    return spec


class FromConfig:
    """An argparse default taken from plant.yaml when the command runs (see ``resolve``).

    ``key``: 'section.name' in plant.yaml; ``convert``: value -> what the option holds (e.g. a
    [start, stop, step] list -> 'START:STOP:STEP'). str() (what --help shows) is the shipped value
    with its unit and key.
    """

    def __init__(self, key: str, convert=None, kind=None, flag: str = ""):
        self.key, self.convert, self.kind, self.flag = key, convert, kind, flag
        _field(key)                       # a typo here fails at import, not at run time

    def checked(self, cfg: dict):
        """The value, held to the option's own type= check too (e.g. a grid of 2 or more speeds),
        so a --config file cannot give what the command line may not."""
        v = self.value(cfg)
        if self.kind is not None:
            try:
                self.kind(v if isinstance(v, str) else repr(v))
            except (argparse.ArgumentTypeError, ValueError) as exc:
                raise ValueError(f"plant.yaml {self.key} (the default of {self.flag}): {exc}") from None
        return v

    def value(self, cfg: dict):
        section, name = self.key.split(".")
        v = cfg[section][name]
        return self.convert(v) if self.convert else v

    def __str__(self) -> str:
        section, name = self.key.split(".")
        try:
            raw = load_config()[section][name]
        except (SettingsError, OSError) as exc:   # help still prints with a broken shipped file
            return f"plant.yaml {self.key} ({exc})"
        unit = getattr(_field(self.key), "unit", "")
        given = f"{_show(raw)}{' ' + unit if unit else ''}"
        if self.convert is None:
            return f"{given} (plant.yaml {self.key})"
        return f"{_show(self.convert(raw))} (from plant.yaml {self.key} = {given})"

    __repr__ = __str__


def _show(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ", ".join(_show(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, float) else str(v)


def config_option(parser, flag: str, key: str, kind, metavar: str, convert=None, extra: str = "") -> None:
    """An option whose default and help come from plant.yaml's ``key`` (the one source of truth).

    A value given on the command line is held to the key's cross-field rules too (``resolve``)."""
    action = parser.add_argument(flag, type=kind, metavar=metavar,
                                 default=FromConfig(key, convert, kind, flag), help=key_help(key, extra))
    keys = parser.get_default("_config_keys")
    if keys is None:
        keys = {}
        parser.set_defaults(_config_keys=keys)
    keys[action.dest] = (key, flag)


def key_help(key: str, extra: str = "") -> str:
    """Help text of an option from the plant.yaml schema: meaning, unit; the default is appended
    by argparse.ArgumentDefaultsHelpFormatter."""
    f = _field(key)
    unit = f" [{f.unit}]" if getattr(f, "unit", "") else ""
    return f"{f.help}{unit}{'; ' + extra if extra else ''}"


def resolve(args) -> dict:
    """Read the settings (``--config`` over the shipped plant.yaml, strictly) and put them in place
    of every FromConfig default of ``args``; returns the whole plant.yaml dict."""
    cfg = load_config(getattr(args, "config", None))
    keys = getattr(args, "_config_keys", None) or {}
    given = {dest: getattr(args, dest) for dest in keys
             if not isinstance(getattr(args, dest, None), FromConfig)}
    for name, value in list(vars(args).items()):
        if isinstance(value, FromConfig):
            setattr(args, name, value.checked(cfg))
    args.settings = cfg
    cross_check(cfg, keys, given)
    return cfg


def cross_check(cfg: dict, keys: dict, given: dict) -> None:
    """The plant.yaml cross-field rules (a window within its run, f_low < f_high, ...) on the
    settings with the command-line values in place of the file's: a ValueError naming the options
    (``rig CMD: --window: must be <= --duration = 1 s, got 10 s``, exit 2) before anything runs.

    ``keys``: option dest -> (plant.yaml key, flag); ``given``: dest -> value given on the line."""
    section, flags = dict(cfg["analyses"]), {}
    for dest, (key, flag) in keys.items():
        part, name = key.split(".")
        if part != "analyses":
            continue
        flags[name] = flag
        if dest in given and isinstance(section.get(name), float) and not isinstance(given[dest], str):
            section[name] = float(given[dest])
    if not given:
        return
    for check in ANALYSES_SECTION.checks:
        bad = check(section)
        if bad:
            key, reason = bad
            for name in sorted(flags, key=len, reverse=True):
                reason = re.sub(rf"\b{re.escape(name)}\b", flags[name], reason)
            raise ValueError(f"{flags.get(key, key)}: {reason}")


def command(prog: str):
    """Decorator of a command's run(args): settings resolved first; a refused settings file (or
    option value) is one line on stderr and exit code 2, no traceback."""
    def wrap(fn):
        @functools.wraps(fn)
        def run(args) -> int:
            try:
                resolve(args)
                return fn(args)
            except SettingsError as exc:
                print(f"rig {prog}: {exc}", file=sys.stderr)
                return 2
        return run
    return wrap


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", metavar="FILE", default=None, type=T.existing_file,
                        help="a plant.yaml read in place of the shipped config/plant.yaml (strictly: "
                             "an unknown key or a bad value stops with file:line: key); keys it "
                             "leaves out keep the shipped values")
    parser.add_argument("--structure", metavar="FILE", default=None, type=T.existing_file,
                        help="a structure.yaml in place of the shipped config/structure.yaml "
                             "(plate parameters, docs/structure.md)")


def add_plant_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument("--linear", action="store_true",
                        default=FromConfig("plant.nonlinear", lambda v: not v),
                        help="linear structure (F_N = 0) instead of the von Karman plate "
                             "(docs/plant.md)")
    parser.add_argument("--inplane", choices=("modes", "exact"),
                        default=FromConfig("plant.inplane_option"),
                        help=key_help("plant.inplane_option", "docs/structure.md"))
    parser.add_argument("--form", choices=("rom", "full"), default=FromConfig("plant.form"),
                        help=key_help("plant.form", "docs/plant.md"))
    parser.add_argument("--load-point", choices=LOAD_POINTS, default=FromConfig("plant.load_point"),
                        help=key_help("plant.load_point"))
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object on stdout (no progress bar)")
    parser.add_argument("--plot", metavar="DIR", default=None, type=T.output_dir,
                        help="write PNG plots into DIR")


def _opt(args, name, default):
    v = getattr(args, name, default)
    return default if isinstance(v, FromConfig) else v


#: Bytes a run holds per time step (gust, w/h and dw/dt, their pieces joined, the time axis, ...):
#: the estimate ``check_run_fits`` compares with the memory available.
BYTES_PER_STEP = 64


#: Fewest time steps a run (or an analysed window) may have: fewer make no spectrum, no rms.
MIN_STEPS = 4


def check_run_fits(option: str, seconds: float, U: float, bytes_per_step: int = BYTES_PER_STEP,
                   min_steps: int = MIN_STEPS) -> None:
    """Refuse (ValueError naming ``option``) a run of ``seconds`` at airspeed U whose time steps
    (dt = dx / U) would need more memory than this machine has available, or that has fewer
    than ``min_steps`` steps; before any plant is built."""
    dt = BOX_LENGTH_M / U
    steps = seconds / dt
    if round(steps) < min_steps:
        raise ValueError(f"{option}: {seconds:g} s at {U:g} m/s is {round(steps)} time steps of "
                         f"dt = dx/U = {dt:.3g} s, at least {min_steps} needed")
    T.check_fits_memory(option, steps, bytes_per_step, f"time steps (dt = dx/U = {dt:.3g} s)")


def check_gust(option: str, spec: dict, U: float) -> None:
    """Refuse (ValueError naming ``option``) a gust the gust_generator source would refuse at the
    plant's rate U / dx (above Nyquist, beyond the small-angle limit, ...) before anything runs."""
    from gust_generator.sources.factory import build_source
    try:
        build_source(dict(spec), U / BOX_LENGTH_M)
    except ValueError as exc:
        raise ValueError(f"{option}: {exc} (at {U:g} m/s)") from None


def check_disturbance(args, option: str = "--disturbance") -> float:
    """The initial disturbance w/h: finite and |w/h| below plant.divergence_bound_w_over_h (the
    von Karman plate model is meant for w ~ h; beyond the bound a run stops at its first step)."""
    d = float(getattr(args, "disturbance"))
    bound = float(args.settings["plant"]["divergence_bound_w_over_h"])
    if not abs(d) < bound:
        raise ValueError(f"{option}: |w/h| must be < plant.divergence_bound_w_over_h = {bound:g} "
                         f"(the plate model is meant for w ~ h), got {d:g}")
    return d


def plant_config(args, **overrides) -> PlantConfig:
    """PlantConfig of plant.yaml (the --config file over the shipped one) with the CLI choices."""
    cfg = PlantConfig.from_yaml(getattr(args, "config", None))
    linear = _opt(args, "linear", not cfg.nonlinear)
    changes = dict(nonlinear=not linear, inplane_option=_opt(args, "inplane", cfg.inplane_option),
                   form=_opt(args, "form", cfg.form),
                   load_point=_opt(args, "load_point", cfg.load_point))
    changes.update(overrides)
    return replace(cfg, **changes)


def plant_from_args(args, U: float, **overrides):
    return build_plant(U=U, config=plant_config(args, **overrides),
                       structure=getattr(args, "structure", None))


def emit(args, result: dict, text_lines) -> None:
    if getattr(args, "json", False):
        print(json.dumps(result))
    else:
        for line in text_lines:
            print(line)


def plot_dir(args) -> Path | None:
    d = getattr(args, "plot", None) or getattr(args, "out", None)
    if d is None:
        return None
    p = Path(d)
    p.mkdir(parents=True, exist_ok=True)
    return p


def plot_if_asked(args, plot, res) -> Path | None:
    """plot(res, dir) into the --plot/--out directory when one was given; returns it (or None)."""
    out = plot_dir(args)
    if out:
        plot(res, out)
    return out


# -- progress -------------------------------------------------------------------------------------

def show_progress(args) -> bool:
    """A progress bar only on a terminal (stderr) and never with --json."""
    return not getattr(args, "json", False) and sys.stderr.isatty()


@contextmanager
def progress(args, label: str, total: float):
    """A rich progress bar on stderr (see ``show_progress``); yields advance(n=1)."""
    if not show_progress(args):
        yield lambda n=1: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TaskProgressColumn, TextColumn, TimeElapsedColumn
    with Progress(TextColumn(f"[bold]{label}[/]"), BarColumn(), TaskProgressColumn(),
                  TimeElapsedColumn(), console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(label, total=total)
        yield lambda n=1: bar.advance(task, n)


#: Most time steps of one compiled plant call: Python sees Ctrl-C only between calls, so a long run
#: goes in pieces of this many (about a second each) and stops within one of them.
MAX_PIECE_STEPS = 2 ** 18


def run_gust(plant, gust, progress=None, pieces: int = 50) -> RunResult:
    """plant.run(gust) without mode histories; with ``progress(n_samples)``, in pieces so a bar
    can move, and always in pieces of at most MAX_PIECE_STEPS so Ctrl-C stops it (the plant keeps
    its state between calls, so the result is the same)."""
    gust = np.asarray(gust, float)
    if progress is None and gust.size <= MAX_PIECE_STEPS:
        return plant.run(gust, record_modes=False)
    tick = progress if progress is not None else (lambda n: None)
    pieces = max(1, pieces if progress is not None else 1, -(-gust.size // MAX_PIECE_STEPS))
    edges = np.linspace(0, gust.size, pieces + 1).astype(int)
    parts = []
    for a, b in zip(edges[:-1], edges[1:]):
        if b <= a:
            continue
        r = plant.run(gust[a:b], record_modes=False)
        parts.append(r)
        tick(b - a)
        if r.status != 0:
            break
    if not parts:
        return plant.run(gust[:0], record_modes=False)
    last = parts[-1]
    return RunResult(plant.dt, np.concatenate([p.w_over_h for p in parts]),
                     np.concatenate([p.w_dot_m_s for p in parts]), None, None, last.status,
                     last.reason)


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, out: Path, name: str) -> list:
    """Lay out, write out/NAME.png (110 dpi), close; [path]."""
    fig.tight_layout()
    p = Path(out) / f"{name}.png"
    fig.savefig(p, dpi=110)
    pyplot().close(fig)
    return [p]


def rms(x) -> float:
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")
