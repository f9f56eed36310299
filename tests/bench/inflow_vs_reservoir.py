#!/usr/bin/env python3
"""The similarity scene against the reservoir set-up at the same incoming state (issue 17 item 3; manuals/benchmarks.md
"Inflow boundary against the reservoir").

    tests/bench/inflow_vs_reservoir.py GRANJUMP RUN [--seeds N] [--design-arg ARG ...] [CASE ...]
    tests/bench/inflow_vs_reservoir.py --table RUN/summary.json     (the table of a finished run; no scipy needed)

For each 2-D case of data/validation/index.toml (default: one at low, mid and high F): N seeds (init.seed 1..N) of its
reservoir scene at paper fidelity on one thread (`granjump simulate`, then `granjump measure`); the mean of their
measured incoming state (h, u, phi at the jump start) becomes a size case, which `granjump validate --design --seeds
N` re-simulates with the inflow boundary. Prints, per case, L and h2 (h at the jump end) of both set-ups with the
relative difference of the means and its Welch 95 % interval (tests/peers/seed_stats.py), the achieved F and h/d,
and the CPU time per seed of each (the inflow's with and without its inlet-tuning runs), with the time split of
the inflow runs: injection (template), transient (to the strict steady state), steady window (snapshots).
Resumable: a finished run (its JSON present) is not re-run. Writes RUN/summary.json. Needs python3-scipy.
"""
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "peers"))

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEFAULT = ["2d-z20-mb030-H15", "2d-z24-mb024-H10", "2d-z35-mb005-H10"]


def cpu_of(pid_cmd):
    """Run a command and return (completed process, CPU seconds of the child)."""
    before = os.times()
    r = subprocess.run(pid_cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    after = os.times()
    return r, (after.children_user - before.children_user) + (after.children_system - before.children_system)


def reservoir_seed(gj, case, seed, rdir):
    """One seed of the case's reservoir scene: measure.json (with the simulate CPU in cpu_s) or None."""
    done = os.path.join(rdir, f"seed-{seed}.json")
    if os.path.exists(done):
        return json.load(open(done))
    scene = open(os.path.join(ROOT, "data", "validation", "scenes", case + ".toml")).read()
    scene = re.sub(r"^seed\s*=.*$", f"seed = {seed}", scene, flags=re.M)
    if not re.search(r"^seed\s*=", scene, flags=re.M):
        scene = scene.replace("[init]\n", f"[init]\nseed = {seed}\n")
    sfile = os.path.join(rdir, f"seed-{seed}.toml")
    open(sfile, "w").write(scene)
    snaps = os.path.join(rdir, f"snaps-{seed}")
    subprocess.run(["rm", "-rf", snaps])
    sim, cpu = cpu_of([gj, "simulate", "--scene", sfile, "--fidelity", "paper", "--threads", "1", "--no-progress",
                       "--snapshots", snaps, "--flux-csv", os.path.join(rdir, f"flux-{seed}.csv"), "--format", "json"])
    rec = {"seed": seed, "cpu_s": cpu, "verdict": None}
    if sim.returncode != 0:
        rec["verdict"] = sim.stderr.strip()[-300:]
    else:
        j = json.loads(sim.stdout)
        rec["verdict"] = j["verdict"]
        rec["simulate"] = {"times": j["times"], "grains": j["grains"], "performance": j["performance"]}
        m = subprocess.run([gj, "measure", "--snapshots", snaps, "--format", "json"], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
        if m.returncode == 0:
            mj = json.loads(m.stdout)
            rec["measured"] = {"h_m": mj["incoming"]["h_m"], "u_m_s": mj["incoming"]["u_m_s"],
                               "phi": mj["incoming"]["phi"], "F": mj["froude"]["F"], "L_m": mj["jump"]["length_m"],
                               "h2_m": mj["downstream"]["h_m"]}
    subprocess.run(["rm", "-rf", snaps])  # the measurement is kept, the snapshots are not
    with open(done + ".tmp", "w") as f:
        json.dump(rec, f, indent=1)
    os.replace(done + ".tmp", done)
    return rec


def table(summary_file):
    """The comparison table of a summary.json, one case per row."""
    s = json.load(open(summary_file))
    print(f"seeds per set-up: {s['seeds']}")
    print("case | F reservoir | F inflow | L reservoir [m] | L inflow [m] | L difference (95 %) | h2 reservoir [m] | "
          "h2 inflow [m] | h2 difference (95 %) | CPU per seed reservoir [s] | inflow [s] | ratio | with tuning")
    for case, r in s["cases"].items():
        L, h = r["L_difference"], r["h2_difference"]
        print(f"{case} | {r['reservoir']['F'][0]:.3f} | {r['inflow']['F'][0]:.3f} | {L['mean_g']:.3f} | "
              f"{L['mean_y']:.3f} | {100 * L['rel']:+.1f} % +- {100 * L['half']:.1f} % | {h['mean_g']:.3f} | "
              f"{h['mean_y']:.3f} | {100 * h['rel']:+.1f} % +- {100 * h['half']:.1f} % | "
              f"{r['reservoir']['cpu_s_per_seed']:.1f} | {r['inflow']['cpu_s_per_seed']:.1f} | {r['cpu_ratio']:.2f} | "
              f"{r['cpu_ratio_with_tuning']:.2f}")
        sp = r["inflow"]["time_split"]
        n = len(sp)
        print(f"{case} inflow time split, mean of {n} seeds [s]: template {sum(x['template_s'] for x in sp) / n:.2f}, "
              f"transient {sum(x['transient_s'] for x in sp) / n:.2f}, steady window "
              f"{sum(x['steady_window_s'] for x in sp) / n:.2f}; tuning runs {r['inflow']['tuning_runs']}")
    for case, why in s.get("failed", {}).items():
        print(f"{case}: {why}")


def main():
    args = sys.argv[1:]
    if len(args) == 2 and args[0] == "--table":
        return table(args[1])
    if len(args) < 2:
        sys.exit(__doc__)
    global mse, no_nan, welch
    from seed_stats import mse, no_nan, welch  # noqa: E402  (scipy)
    gj, out = os.path.abspath(args[0]), os.path.abspath(args[1])
    seeds = 6
    if "--seeds" in args:
        i = args.index("--seeds")
        seeds = int(args[i + 1])
        del args[i:i + 2]
    extra = []  # --design-arg ARG: passed to validate --design (e.g. --design-arg --prefill)
    while "--design-arg" in args:
        i = args.index("--design-arg")
        extra.append(args[i + 1])
        del args[i:i + 2]
    cases = args[2:] or DEFAULT
    os.makedirs(out, exist_ok=True)
    summary = {"seeds": seeds, "cases": {}}
    for case in cases:
        rdir = os.path.join(out, case, "reservoir")
        os.makedirs(rdir, exist_ok=True)
        res = [reservoir_seed(gj, case, s, rdir) for s in range(1, seeds + 1)]
        ok = [r for r in res if "measured" in r]
        print(f"{case}: reservoir {len(ok)} of {seeds} seeds measured", flush=True)
        if len(ok) < 2:
            continue
        mean = {k: sum(r["measured"][k] for r in ok) / len(ok) for k in ("h_m", "u_m_s", "phi")}
        scene = open(os.path.join(ROOT, "data", "validation", "scenes", case + ".toml")).read()
        get = lambda key: float(re.search(rf"^{key}\s*=\s*([0-9.eE+-]+)", scene, flags=re.M).group(1))
        mu = get("mu") if re.search(r"^mu\s*=", scene, flags=re.M) else 0.54
        dcase = os.path.join(out, case, "case.toml")
        open(dcase, "w").write(
            f"# the mean incoming state of {len(ok)} reservoir seeds of {case}\n"
            f'dim = "2d"\nh = {mean["h_m"]!r}\nu = {mean["u_m_s"]!r}\nphi = {mean["phi"]!r}\n'
            f"slope_deg = {get('slope_deg')!r}\nd = {get('d_m')!r}\nmu_b = {get('mu_b')!r}\nmu = {mu!r}\n")
        ddir = os.path.join(out, case, "inflow")
        djson = os.path.join(out, case, "design.json")
        if not os.path.exists(djson):
            env = dict(os.environ, GRANJUMP_CACHE_DIR=os.path.join(out, "cache"))
            r = subprocess.run([gj, "validate", "--design", dcase, "--seeds", str(seeds), "--threads", "1",
                                "--format", "json", "--results", ddir] + extra, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=env)
            if r.returncode != 0:
                why = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"exit {r.returncode}"
                summary.setdefault("failed", {})[case] = f"validate --design: {why}"
                print(f"{case}: validate --design failed: {why}")
                continue
            open(djson, "w").write(r.stdout)
        d = json.load(open(djson))
        # the seeds are the last tuning run and the runs after it
        last_tuning = max(i for i, x in enumerate(d["runs"]) if x["tuning"])
        seed_runs = [x for x in d["runs"][last_tuning:] if x["measured"]]
        tuning_cpu = sum(x["cpu_s"] for x in d["runs"][:last_tuning])
        inf_L = [x["L_m"] for x in seed_runs]
        inf_h2 = [x["h2_m"] for x in seed_runs]
        res_L = [r["measured"]["L_m"] for r in ok]
        res_h2 = [r["measured"]["h2_m"] for r in ok]
        wL, wh = welch(res_L, inf_L), welch(res_h2, inf_h2)
        cpu_res = sum(r["cpu_s"] for r in ok) / len(ok)
        cpu_inf = sum(x["cpu_s"] for x in seed_runs) / len(seed_runs)
        cpu_inf_tuned = (sum(x["cpu_s"] for x in seed_runs) + tuning_cpu) / len(seed_runs)
        split = []
        for x in seed_runs:
            sj = json.load(open(os.path.join(ddir, f"run-{x['run']}", "simulate.json")))
            wall, at = sj["performance"]["wall_s"], sj["performance"]["wall_at_steady_s"]
            tpl = sj["inflow"]["template"]["wall_s"]  # (the run's wall time includes building the template)
            split.append({"template_s": tpl, "transient_s": (at if at is not None else wall) - tpl,
                          "steady_window_s": wall - at if at is not None else 0.0, "wall_s": wall})
        rec = {"reservoir": {"seeds": len(ok), "L_m": mse(res_L), "h2_m": mse(res_h2),
                             "F": mse([r["measured"]["F"] for r in ok]), "cpu_s_per_seed": cpu_res},
               "inflow": {"seeds": len(seed_runs), "L_m": mse(inf_L), "h2_m": mse(inf_h2),
                          "F": mse([x["F"] for x in seed_runs]), "target_F": d["target"]["F"],
                          "achieved_h_over_d": d["achieved"]["h_over_d"], "target_h_over_d": d["target"]["h_over_d"],
                          "cpu_s_per_seed": cpu_inf, "cpu_s_per_seed_with_tuning": cpu_inf_tuned,
                          "tuning_runs": last_tuning, "time_split": split},
               "L_difference": wL, "h2_difference": wh,
               "cpu_ratio": cpu_inf / cpu_res, "cpu_ratio_with_tuning": cpu_inf_tuned / cpu_res}
        summary["cases"][case] = rec
        print(f"{case}: F {rec['reservoir']['F'][0]:.3f} (inflow {rec['inflow']['F'][0]:.3f}); "
              f"L {wL['mean_g']:.4g} / {wL['mean_y']:.4g} m: {100 * wL['rel']:+.1f} % +- {100 * wL['half']:.1f} %; "
              f"h2 {wh['mean_g']:.4g} / {wh['mean_y']:.4g} m: {100 * wh['rel']:+.1f} % +- {100 * wh['half']:.1f} %; "
              f"CPU per seed {cpu_res:.1f} / {cpu_inf:.1f} s (ratio {rec['cpu_ratio']:.3f}; with tuning "
              f"{rec['cpu_ratio_with_tuning']:.3f})", flush=True)
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(no_nan(summary), f, indent=1)


if __name__ == "__main__":
    main()
