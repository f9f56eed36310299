"""Shared by the cross-engine scripts (yade_crosscheck.sh, lammps_standing_jump_3d.sh): reading the per-seed
JSON, seed means with their standard errors, Welch's interval and t test of the relative difference of two
engines' means (scipy.stats, Debian python3-scipy), strict JSON, and the committable copy of a run's files."""
import json
import math
import os
import re

from scipy import stats


def load(p):
    """A JSON file, or None when it is missing or unreadable."""
    try:
        with open(p) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def mse(x):
    """Mean and standard error of the mean (NaN for one value)."""
    n = len(x)
    mu = sum(x) / n
    return mu, (math.sqrt(sum((v - mu) ** 2 for v in x) / (n - 1) / n) if n > 1 else float("nan"))


def welch(g, y):
    """Relative difference of the means, mean(y)/mean(g) - 1, with its standard error sqrt(SE_g^2 + SE_y^2)/mean(g),
    the Welch-Satterthwaite degrees of freedom, the half-width of its 95 % interval and Welch's two-sided p
    (NaN where one engine has a single value or the scatter is zero)."""
    mg, sg = mse(g)
    my, sy = mse(y)
    rel = my / mg - 1
    rel_se = math.sqrt(sg ** 2 + sy ** 2) / abs(mg)
    if len(g) > 1 and len(y) > 1 and rel_se > 0:
        nu = (sg ** 2 + sy ** 2) ** 2 / (sg ** 4 / (len(g) - 1) + sy ** 4 / (len(y) - 1))
        half = stats.t.ppf(0.975, nu) * rel_se
        p = 2 * stats.t.sf(abs(rel) / rel_se, nu)
    else:
        nu = half = p = float("nan")
    return {"mean_g": mg, "se_g": sg, "mean_y": my, "se_y": sy, "rel": rel, "rel_se": rel_se, "nu": nu,
            "half": half, "p": p}


def no_nan(v):
    """Strict JSON: an undefined standard error or p value (one seed) is null."""
    if isinstance(v, dict):
        return {k: no_nan(x) for k, x in v.items()}
    if isinstance(v, list):
        return [no_nan(x) for x in v]
    return None if isinstance(v, float) and v != v else v


_ABSOLUTE_PATH = re.compile(r'"(/[^"]*)"')  # a JSON string value that is an absolute path


def copy_relative(src, dst, run_dir=None):
    """Copies a run's file for committing: JSON text kept byte for byte but its absolute paths cut to file names;
    in other text files the prefix run_dir/ (when given) is cut."""
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    with open(src, errors="replace") as f:
        text = f.read()
    if src.endswith(".json"):
        text = _ABSOLUTE_PATH.sub(lambda m: '"%s"' % os.path.basename(m.group(1).rstrip("/")), text)
        json.loads(text)
    elif run_dir:
        text = text.replace(run_dir + "/", "")
    with open(dst + ".part", "w") as f:
        f.write(text)
    os.replace(dst + ".part", dst)
