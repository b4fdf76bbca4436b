"""The natural-bed study: the deposited beds, and their surface grains tested in place (config ``natural``).

Beds (config ``natural_bed``, ``natural_beds``): every shape of ``natural_beds.shapes`` (the
``natural_bed`` fields it replaces) on every seed of ``natural_beds.seeds``; a bed is named
``<sphere|f<f>>_s<seed>_<8 hex digits of its input hash>`` (:func:`bed_names`), so a bed whose inputs
change is a new bed and a finished one is never made again. Its files are
``{output_dir}/natural/beds/<name>/`` (bed.npz and bed.json from the deposition, stats.json and
surface_grains.csv from the statistics).

Test grains (config ``natural``): on every bed, for every option set of ``natural.options`` (a name
and the fields of :class:`yade_scripts.natural.inplace.NaturalOptions`), the first ``n_grains`` of the
bed's pick order (:func:`yade_scripts.natural.inplace.pick_order`), each at every ``re_star`` (the bed's
Re*, u* D50 / nu). Every option set tests the same grains, so options are compared grain by grain. The
pick is resolved by the engine from the bed's surface grains when the case runs (the grains are not
known before the bed is made); the case is named by the bed, the option set, the pick and Re*::

    nat_<bed>_<option>_k<pick>_re<Re*>_<key>

``key``: eight hex digits of the model and DEM settings (the natural section's ``dem`` over the study's),
the numerics version, the option set's fields and the in-place scene's version
(:data:`yade_scripts.natural.inplace.INPLACE_VERSION`), so changed options make new cases. The realisations
run in batches of ``batch_size`` picks per bed and option set, each at all its Re* (one YADE process
per batch: a grain's settled state serves all its Re*).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass

from scripts.plan.batching import Batch, _digest
from scripts.plan.config import ConfigError
from scripts.plan.naming import settings_hash
from yade_scripts.engine.settings import NUMERICS_VERSION, DemSettings, SettingsError

__all__ = ["NaturalCase", "NaturalStudy", "bed_names", "bed_label"]


def bed_label(shape) -> str:
    """``sphere`` or ``f<f>`` of a ``natural_beds.shapes`` entry."""
    return "sphere" if shape.get("shape", "sphere") == "sphere" else f"f{float(shape['f']):g}"


def bed_names(config) -> dict:
    """bed name -> (the natural_bed fields it replaces, seed, BedSpec), every shape on every seed.
    Raises ConfigError naming the entry for a bed the spec refuses (too thin, box too small, ...)."""
    from yade_scripts.natural.spec import BedSpecError, input_hash, load_spec

    beds = {}
    nb = config.get("natural_beds") or {}
    for i, shape in enumerate(nb.get("shapes") or []):
        for seed in nb.get("seeds") or []:
            try:
                spec = load_spec(mapping=config, seed=seed, overrides=shape)
            except BedSpecError as exc:
                raise ConfigError(f"invalid config:\n  natural_beds.shapes[{i}] (natural_bed with {shape}): {exc}") from None
            beds[f"{bed_label(shape)}_s{seed}_{input_hash(spec)[:8]}"] = (dict(shape), int(seed), spec)
    return beds


@dataclass(frozen=True)
class NaturalCase:
    """One test grain of one bed with one option set at one Re* (see the module)."""

    f: float
    sphericity: float
    re_star: float
    regime: str
    key: str
    bed: str  # the bed's name
    bed_path: str  # its bed.npz
    bed_hash: str  # the first 16 hex digits of its input hash
    bed_seed: int
    option: str  # the option set's name
    options: tuple  # its fields, sorted (key, value) pairs
    index: int  # the pick
    dem: DemSettings = None
    alpha_deg: float = 0.0
    yaw_deg: float = 0.0
    replica: int = 0
    ensemble: str = ""

    @property
    def name(self) -> str:
        return f"nat_{self.bed}_{self.option}_k{self.index:04d}_re{self.re_star:g}_{self.key}"

    def spec_fields(self) -> dict:
        return {"natural": {"bed": self.bed_path, "bed_hash": self.bed_hash, "pick": self.index, **dict(self.options)}}

    def meta(self) -> dict:
        return {"case": self.name, "f": self.f, "sphericity": self.sphericity, "alpha_deg": 0.0, "yaw_deg": 0.0,
                "re_star": self.re_star, "regime": self.regime, "settings_hash": self.key,
                "numerics_version": NUMERICS_VERSION, "replica": 0, "natural_bed": self.bed,
                "natural_bed_seed": self.bed_seed, "natural_option": self.option, "index": self.index}


class NaturalStudy:
    """The ``natural`` section of a resolved config, with its beds (see the module)."""

    def __init__(self, cfg, study):
        from analytic.shape import sphericity
        from yade_scripts.natural.inplace import NaturalError, NaturalOptions

        self.cfg = cfg
        self.beds = bed_names(study.config)
        if not self.beds:
            raise ConfigError("invalid config:\n  natural: needs beds: natural_beds.shapes and natural_beds.seeds are "
                              "empty")
        self.re_star = [float(r) for r in cfg["re_star"]]
        self.n_grains = int(cfg["n_grains"])
        self.batch_size = int(cfg.get("batch_size", 20))
        self.bootstrap = int(cfg.get("bootstrap", 2000))
        self.seed = int(cfg.get("seed", 1))
        self.reference = cfg.get("reference")
        try:
            self.dem = DemSettings.from_mapping({**study.dem.as_dict(), **(cfg.get("dem") or {})})
        except SettingsError as exc:
            raise ConfigError(f"invalid config:\n  natural.dem: {exc}") from None
        self.model = study.model
        self.options = {}
        for i, entry in enumerate(cfg.get("options") or [{"name": "default"}]):
            entry = dict(entry)
            name = entry.pop("name")
            if name in self.options:
                raise ConfigError(f"invalid config:\n  natural.options[{i}].name = {name!r} repeats an earlier option "
                                  "set: each name may be used once")
            try:
                opts = NaturalOptions.from_mapping(entry)
            except NaturalError as exc:
                raise ConfigError(f"invalid config:\n  natural.options[{i}]: {exc}") from None
            for bed, (_, _, spec) in self.beds.items():
                half = 0.5 * min(spec.plan_x, spec.plan_z)
                if opts.reach + 0.5 * spec.longest_grain > half:
                    raise ConfigError(f"invalid config:\n  natural.options[{i}].reach = {opts.reach:g} D50 is too long "
                                      f"for the bed {bed} (box {spec.plan_x:g} x {spec.plan_z:g} D50): a grain and its "
                                      f"neighbours within reach must fit in half the periodic box, reach <= "
                                      f"{half - 0.5 * spec.longest_grain:.3g}")
            self.options[name] = opts
        for bed, (_, _, spec) in self.beds.items():
            if spec.f_sd > 0.0:
                raise ConfigError(f"invalid config:\n  natural_beds: the bed {bed} has a shape distribution (f_sd = "
                                  f"{spec.f_sd:g}): grains tested in place need beds of one shape (f_sd = 0)")
        self._sphericity = sphericity
        base = settings_hash(self.model, self.dem)
        from yade_scripts.natural.stats import StatsOptions

        try:  # the exposure and pivot the cases read come from these
            stats = dataclasses.asdict(StatsOptions.from_mapping(study.config.get("natural_bed_stats") or {}))
        except ValueError as exc:
            raise ConfigError(f"invalid config:\n  natural_bed_stats: {exc}") from None
        from yade_scripts.natural.inplace import INPLACE_VERSION

        self.keys = {name: hashlib.sha1(json.dumps({"base": base, "options": o.key_dict(), "stats": stats,
                                                    "inplace_version": INPLACE_VERSION},
                                                   sort_keys=True).encode()).hexdigest()[:8]
                     for name, o in self.options.items()}
        self.output_dir = study.output_dir

    def bed_dir(self, bed) -> str:
        return f"{self.output_dir}/natural/beds/{bed}"

    def bed_f(self, bed) -> float:
        spec = self.beds[bed][2]
        return 1.0 if spec.shape == "sphere" else float(spec.f)

    def cases(self) -> list:
        from yade_scripts.natural.spec import input_hash

        out = []
        for bed, (_, seed, spec) in sorted(self.beds.items()):
            f = self.bed_f(bed)
            for name, opts in self.options.items():
                fields = tuple(sorted(opts.as_dict().items()))
                for k in range(self.n_grains):
                    for r in self.re_star:
                        out.append(NaturalCase(f, float(self._sphericity(f)), r, self.model.branch(r), self.keys[name],
                                               bed, f"{self.bed_dir(bed)}/bed.npz", input_hash(spec)[:16], seed, name,
                                               fields, k, dem=self.dem))
        return out

    def batches(self) -> dict:
        """``batch_size`` picks of one bed and option set, each at all its Re*, by batch name
        ``nat_<bed>_<option>_<key>_b<chunk>_<n>x<digest>``."""
        groups = {}
        for c in self.cases():
            groups.setdefault((c.bed, c.option, c.index // self.batch_size), []).append(c)
        out = {}
        for (bed, option, chunk), group in sorted(groups.items()):
            group = tuple(sorted(group, key=lambda c: (c.index, c.re_star)))
            b = Batch(f"nat_{bed}_{option}_{self.keys[option]}_b{chunk:03d}_{len(group)}x{_digest(group)}", group)
            out[b.name] = b
        return out
