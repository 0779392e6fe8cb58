"""The default campaign's runs: the workflow config's (case, chi_f, R, seed) -> a silodem run
spec, the fill spec shared by a (case, chi_f, seed), the run paths' number format."""
from __future__ import annotations

import copy
import itertools

from silodem.spec import SpecError, load_spec


def merged(base: dict, over: dict) -> dict:
    """``base`` with ``over`` merged in, nested mappings key by key (copies)."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def run_spec(case: str, case_config: dict, run_config: dict, chi_f: float, orifice_radius: float, seed: int) -> dict:
    """Spec mapping of one run.  case_config holds silo_radius and n_particles or fill_height
    (and optional material overrides, and ``run``: spec keys for this case only, merged over
    run_config); run_config holds spec keys shared by every run."""
    spec = merged(run_config, case_config.get("run") or {})
    spec.update(case=case, chi_f=float(chi_f), orifice_radius=float(orifice_radius), seed=int(seed))
    for key in ("silo_radius", "n_particles", "fill_height", "density", "r_fine", "r_coarse"):
        if case_config.get(key) is not None:
            spec[key] = case_config[key]
    return spec


def fill_spec(case: str, case_config: dict, run_config: dict, chi_f: float, seed: int) -> dict:
    """Spec of the settled fill shared by every R of (case, chi_f, seed): a run spec with the
    smallest R of the case (the fill does not depend on R)."""
    return run_spec(case, case_config, run_config, chi_f, min(case_config["orifice_radius"]), seed)


def path_number(x) -> str:
    """Number as it appears in run paths, exactly (0.16 -> '0.16', 1.0 -> '1', 0.0123456789 ->
    '0.0123456789'): float(path_number(x)) == x, so two values never share a path."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def check_specs(config: dict) -> None:
    """Validate every run's spec and its fill's (silodem.spec.load_spec) when the workflow is
    planned; raises SpecError naming the run (case, chi_f, R, seed) and the key."""
    for r in run_table(config):
        case = config["campaign"][r["case"]]
        specs = (("run", run_spec(r["case"], case, config["run"], float(r["chi"]), float(r["R"]), r["seed"])),
                 ("fill", fill_spec(r["case"], case, config["run"], float(r["chi"]), r["seed"])))
        for what, spec in specs:
            try:
                load_spec(spec)
            except SpecError as exc:
                raise SpecError(f"config: the {what} spec of case={r['case']} chi_f={r['chi']} R={r['R']} "
                                f"seed={r['seed']} is invalid: {exc}") from None


def run_table(config: dict) -> list[dict]:
    """Every run of a workflow config: dicts of case, chi, R (path strings) and seed (int)."""
    return [
        dict(case=case, chi=path_number(chi), R=path_number(R), seed=seed)
        for case, sweep in config["campaign"].items()
        for chi, R, seed in itertools.product(sweep["chi_f"], sweep["orifice_radius"], config["seeds"])
    ]
