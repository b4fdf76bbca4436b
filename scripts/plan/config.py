"""Reading and resolving a study config: the schema, the merged overlays, one checked mapping.

:func:`resolve` turns what Snakemake hands over (config/config.yaml, the overlay files and any
``--config`` overrides, already merged: mappings key by key, lists replaced whole) into one checked
config: values given as strings on the command line are read as the schema's types, defaults are
filled in, the schema (config/schema.yaml) is checked with one line per error (key, value, what is
allowed), and the ``model`` and ``dem`` sections are built by the classes that own them
(:class:`analytic.options.ModelOptions`, :class:`yade_scripts.engine.settings.DemSettings`). Every
script of a run then reads that one resolved file (:func:`write_resolved`, :func:`load_resolved`).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import json
from pathlib import Path

from analytic.options import ModelOptions, OptionError
from scripts.plan._shared import json_schema, yaml_error_text
from yade_scripts.engine.settings import DemSettings, SettingsError, deep_update, load_configs  # noqa: F401

__all__ = ["ConfigError", "ROOT", "SCHEMA", "DEFAULT_CONFIG", "STUDY_SECTIONS", "ADDABLE", "sections_named",
           "resolve", "resolved_path", "write_resolved", "load_resolved", "read_config_file", "write_schema_blocks"]

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "config" / "schema.yaml"
DEFAULT_CONFIG = ROOT / "config" / "config.yaml"


class ConfigError(ValueError):
    """A config value that is not allowed (the message names the key, the value and what is allowed).

    The message is ``invalid config:`` and one indented line per error; :meth:`brief` puts a single error
    on one line, as the command lines print it."""

    def brief(self) -> str:
        lines = str(self).splitlines()
        if len(lines) == 2 and lines[0].rstrip().endswith(":"):
            return f"{lines[0].rstrip()} {lines[1].strip()}"
        return str(self)


# --------------------------------------------------------------------------------------------
# resolving a config


def _yaml_loader():
    """libyaml's safe loader where PyYAML has it (ten times faster than the pure-Python one: every DEM
    batch job reads the configs and the schema), else the pure-Python one; both read the same YAML."""
    import yaml

    return getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@functools.lru_cache(maxsize=None)
def _schema_text_cached(text):
    import yaml

    return yaml.load(text, Loader=_yaml_loader())


def _schema():
    return copy.deepcopy(_schema_text_cached(SCHEMA.read_text(encoding="utf-8")))


def _deref(node, root):
    while isinstance(node, dict) and "$ref" in node:
        ref = node["$ref"]
        assert ref.startswith("#/"), ref
        target = root
        for part in ref[2:].split("/"):
            target = target[part]
        node = target
    return node


_TRUE, _FALSE, _NULL = ("true", "True", "yes"), ("false", "False", "no"), ("null", "~", "None", "")


def _coerce(value, node, root):
    """Read strings (``snakemake --config`` hands nested values over as strings) as the schema's type."""
    node = _deref(node, root)
    if isinstance(value, dict):
        props = node.get("properties", {}) if isinstance(node, dict) else {}
        return {k: _coerce(v, props.get(k, {}), root) for k, v in value.items()}
    if isinstance(value, list):
        item = node.get("items", {}) if isinstance(node, dict) else {}
        return [_coerce(v, item, root) for v in value]
    if not isinstance(value, str) or not isinstance(node, dict):
        return value
    types = node.get("type", [])
    types = [types] if isinstance(types, str) else list(types)
    enum = node.get("enum")
    if enum is not None and value in enum:
        return value
    if "null" in types or (enum is not None and None in enum):
        if value in _NULL:
            return None
    if "boolean" in types:
        if value in _TRUE:
            return True
        if value in _FALSE:
            return False
    if "integer" in types:
        try:
            return int(value)
        except ValueError:
            pass
    if "number" in types:
        try:
            return float(value)
        except ValueError:
            pass
    return value


def _allowed(err):
    """What the schema allows, in words, for a jsonschema error."""
    v, val = err.validator, err.validator_value
    words = {
        "type": lambda: f"a value of type {val if isinstance(val, str) else ' or '.join(val)}",
        "minimum": lambda: f"a number >= {val:g}",
        "maximum": lambda: f"a number <= {val:g}",
        "exclusiveMinimum": lambda: f"a number > {val:g}",
        "exclusiveMaximum": lambda: f"a number < {val:g}",
        "enum": lambda: "one of " + ", ".join(map(repr, val)),
        "minItems": lambda: f"a list of at least {val} item(s)",
        "minProperties": lambda: "exactly one of 'f' or 'sphericity'" if "f" in err.schema.get("properties", {})
        else f"at least {val} key(s)",
        "maxProperties": lambda: "exactly one of 'f' or 'sphericity'" if "f" in err.schema.get("properties", {})
        else f"at most {val} key(s)",
        "required": lambda: "the key(s) " + ", ".join(map(repr, val)),
        "uniqueItems": lambda: "no repeated values",
        "pattern": lambda: f"a string matching {val}",
    }
    return words.get(v, lambda: f"{v} {val!r}")()


def _error_line(err):
    """One line of a schema error: the key, the value and what is allowed (None: an error another
    line of the same value already says better)."""
    where = ".".join(str(p) for p in err.absolute_path) or "(top level)"
    props = err.schema.get("properties", {}) if isinstance(err.schema, dict) else {}
    if err.validator in ("minProperties", "maxProperties") and {"f", "sphericity"} <= set(props) \
            and isinstance(err.instance, dict):  # a shape
        given = [k for k in ("f", "sphericity") if k in err.instance]
        if len(given) == 1:
            return None  # f or sphericity and another key: that key's "unknown key" line says it
        said = "it gives both" if given else "it gives neither"
        return (f"{where} = {json.dumps(err.instance)[:80]} is not allowed: must be exactly one of 'f' or "
                f"'sphericity' ({said})")
    if err.validator == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(err.instance) - set(allowed)) if isinstance(err.instance, dict) else []
        key = f"{where}.{extra[0]}" if extra and where != "(top level)" else (extra[0] if extra else where)
        return f"{key}: unknown key; allowed here: {', '.join(allowed)}"
    if err.validator == "required":
        missing = [k for k in err.validator_value if k not in (err.instance or {})]
        return f"{where}: missing key(s) {', '.join(map(repr, missing))}"
    value = err.instance
    shown = json.dumps(value) if not isinstance(value, (dict, list)) else json.dumps(value)[:80]
    return f"{where} = {shown} is not allowed: must be {_allowed(err)}"


#: The sections of a study that plan work; ``sections`` (resolved) lists those that run.
STUDY_SECTIONS = ("tables", "diagrams", "comparison", "ensemble", "natural", "levers")
#: Sections added after the others: they run by default only where the config has one, so that a study
#: without them resolves as it did before they existed (the same resolved file, the same name).
OPT_IN_SECTIONS = ("natural", "levers")

#: The lists an overlay can extend by one entry instead of copying them whole: ``add_<list>`` in a section
#: (e.g. ``tables: {add_shapes: [{f: 0.65}]}``) appends to that section's ``<list>`` after the merge.
ADDABLE = {"tables": ("shapes", "alpha_deg", "re_star", "yaw_deg"),
           "diagrams": ("shapes", "alpha_deg", "yaw_deg", "dem_re_star", "versus_f_re_star")}


def sections_named(overlays) -> set:
    """The study sections (:data:`STUDY_SECTIONS`) that any of the overlay mappings names.

    >>> sorted(sections_named([{"model": {"psi_deg": 20}}, {"tables": {"re_star": [1]}}]))
    ['tables']
    """
    return {k for o in overlays if isinstance(o, dict) for k in o if k in STUDY_SECTIONS}


def _apply_additions(cfg):
    """Append every ``add_<list>`` of :data:`ADDABLE` to its list (removing the ``add_`` key); an entry
    the list already holds is refused, naming both."""
    for section, keys in ADDABLE.items():
        sec = cfg.get(section)
        if not isinstance(sec, dict):
            continue
        for key in keys:
            extra = sec.pop(f"add_{key}", None)
            if extra is None:
                continue
            base = list(sec.get(key) or [])
            for i, item in enumerate(extra):
                if item in base:
                    raise ConfigError(f"invalid config:\n  {section}.add_{key}[{i}] = {json.dumps(item)} is already in "
                                      f"{section}.{key}: each entry may be listed once")
                base.append(item)
            sec[key] = base


def resolve(config, named=None) -> dict:
    """The one checked config of a study (see the module docstring); raises ConfigError.

    ``named``: the study sections the overlays name (:func:`sections_named`); when it is not empty and
    the config does not set ``sections`` itself, only those sections run. None or empty: all of them.
    """
    import jsonschema

    root = _schema()
    if not isinstance(config, dict):
        raise ConfigError(f"invalid config: the top level must be a mapping of sections (model:, dem:, tables:, "
                          f"...), not a {type(config).__name__}")
    cfg = _coerce(copy.deepcopy(dict(config)), root, root)
    validator_cls = jsonschema.validators.validator_for(root)

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for prop, sub in properties.items():
                if "default" in sub:
                    instance.setdefault(prop, copy.deepcopy(sub["default"]))
        yield from validator_cls.VALIDATORS["properties"](validator, properties, instance, schema)

    filling = jsonschema.validators.extend(validator_cls, {"properties": set_defaults})
    errors = sorted(filling(root).iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        lines = sorted({line for line in map(_error_line, errors) if line is not None})
        raise ConfigError("invalid config:\n  " + "\n  ".join(lines))
    _apply_additions(cfg)
    if cfg.get("sections") is None:
        # natural and levers (added last) run by default only where the config has them: a study without them
        # resolves as it did before the sections existed (the same resolved file, the same name)
        cfg["sections"] = [s for s in STUDY_SECTIONS
                           if (s in named if named else (s not in OPT_IN_SECTIONS or cfg.get(s)))]
    try:
        ModelOptions.from_mapping(cfg.get("model") or {})
    except OptionError as exc:
        raise ConfigError(f"invalid config:\n  model: {exc}") from None
    # every model field spelled out, but those a fluid preset fills kept as given (null: the preset's), so
    # that an overlay or a study that changes the fluid gets that fluid's values
    cfg["model"] = {**{f.name: f.default for f in dataclasses.fields(ModelOptions)}, **(cfg.get("model") or {})}
    try:
        cfg["dem"] = DemSettings.from_mapping(cfg.get("dem") or {}).as_dict()
    except SettingsError as exc:
        raise ConfigError(f"invalid config:\n  dem: {exc}") from None
    from scripts.plan.grid import Study

    Study(cfg)  # the checks the schema cannot make (shapes, ranges that depend on each other)
    return cfg


#: Keys the resolved config file leaves out: where the DEM cases are kept and how the worker is run. They
#: change no result, a DEM batch gets them on its own command line, and a run into a fresh case store
#: (make study-afresh) then writes the same file as the run that made the committed results.
RUN_ONLY = ("case_store", "worker")


def _resolved_text(cfg) -> str:
    import yaml

    from scripts.plan.naming import LATER_DEM_DEFAULTS

    out = {k: v for k, v in cfg.items() if k not in RUN_ONLY}
    dem = out.get("dem")
    if isinstance(dem, dict):  # a DEM setting added later, at the value every earlier run had: as before it
        out["dem"] = {k: v for k, v in dem.items() if not (k in LATER_DEM_DEFAULTS and v == LATER_DEM_DEFAULTS[k])}
    return yaml.safe_dump(out, sort_keys=True)


def resolved_path(cfg, out_dir) -> Path:
    """Where the resolved config ``cfg`` is written: ``out_dir/config/resolved_<hash of its content>.yaml``."""
    digest = hashlib.sha1(_resolved_text(cfg).encode()).hexdigest()[:10]
    return Path(out_dir) / "config" / f"resolved_{digest}.yaml"


def write_resolved(cfg, out_dir) -> Path:
    """Write the resolved config under ``out_dir/config/``, named by its content (:func:`resolved_path`; an
    existing file of the same content is left as it is, so its time stamp says when that config was first
    used)."""
    path = resolved_path(cfg, out_dir)
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".part")
        tmp.write_text("# The resolved config of a study run (python -m scripts.plan): defaults, overlays and\n"
                       "# --config overrides merged and checked. Every step of the run reads this file.\n"
                       + _resolved_text(cfg), encoding="utf-8")
        tmp.replace(path)
    return path


def read_config_file(path):
    """Read a config file; refuse one that is not YAML, or whose top level is not a mapping: ConfigError
    naming the file (and, for bad YAML, the line and column). Returns the mapping (None: empty)."""
    import yaml

    try:
        with open(path, encoding="utf-8") as fh:
            doc = yaml.load(fh, Loader=_yaml_loader())
    except OSError as exc:
        raise ConfigError(f"cannot read config {str(path)!r}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"config {str(path)!r}: not valid YAML{yaml_error_text(exc)}") from None
    if doc is not None and not isinstance(doc, dict):
        raise ConfigError(f"config {str(path)!r}: the top level must be a mapping of sections (model:, dem:, "
                          f"tables:, ...), not a {type(doc).__name__}")
    return doc


def load_resolved(paths, overrides=None) -> dict:
    """The resolved config of config/config.yaml updated by the given files (a resolved file, or
    overlays) and then by ``overrides`` (a mapping, as ``snakemake --config`` gives), as Snakemake
    merges them; raises ConfigError (a file that is not YAML, or not a mapping, is named with the line)."""
    extra = [str(p) for p in paths if Path(p).resolve() != DEFAULT_CONFIG.resolve()]
    config: dict = {}
    overlays = []
    for path in [str(DEFAULT_CONFIG), *extra]:  # merged as load_configs (and snakemake --configfile) do
        doc = read_config_file(path) or {}
        if path != str(DEFAULT_CONFIG):
            overlays.append(doc)
        deep_update(config, doc)
    if overrides:
        overlays.append(overrides)
        deep_update(config, copy.deepcopy(dict(overrides)))
    return resolve(config, named=sections_named(overlays))


def _schema_lines(cls, indent):
    """The declared fields of ``cls`` as the flow-style lines of config/schema.yaml."""
    order = ("type", "enum", "minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum")

    def show(v):
        if isinstance(v, list):
            return "[" + ", ".join('"null"' if x == "null" else ("null" if x is None else show(x)) for x in v) + "]"
        if isinstance(v, float):
            return f"{v:.10g}" if abs(v) < 1e4 and (abs(v) >= 1e-3 or v == 0) else f"{v:.1e}".replace("e-0", "e-")
        return str(v)

    lines = []
    for name, decl in json_schema(cls).items():
        parts = [f"{k}: {show(decl[k])}" for k in order if k in decl]
        lines.append(" " * indent + f"{name}: {{{', '.join(parts)}}}")
    return lines


def write_schema_blocks(path=SCHEMA):
    """Rewrite the ``model`` and ``$defs.dem`` properties of config/schema.yaml from the option classes
    (``python -m scripts.plan --write-schema``); the rest of the file is left as it is."""
    text = Path(path).read_text(encoding="utf-8").splitlines()
    for header, cls in (("  model:", ModelOptions), ("  dem:", DemSettings)):
        start = next(i for i, line in enumerate(text) if line == header
                     and text[i + 1].strip() == "type: object")
        props = next(i for i in range(start, len(text)) if text[i].strip() == "properties:")
        end = props + 1
        while end < len(text) and text[end].startswith(" " * 6):
            end += 1
        text[props + 1:end] = _schema_lines(cls, 6)
    Path(path).write_text("\n".join(text) + "\n", encoding="utf-8")


