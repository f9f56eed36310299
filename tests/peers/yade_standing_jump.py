# YADE (the paper's engine) running granjump's standing-jump scene (kind = "standing_jump", 2-D), for the
# engine cross-check of issue 6, item 7 (tests/peers/yade_crosscheck.sh runs it; not part of ctest).
#
#   yade -n -x yade_standing_jump.py SCENE.toml OUTDIR [--gate-schedule FLUX.csv] [--initial GRAINS.csv]
#        [--snapshot-start T_S] [--end-after T_S] [--outlet replay|control]
#
# Paths must be absolute (inside a YADE script __file__ is the launcher). YADE is not needed by granjump's
# build or tests (Debian: apt-get install yade).
#   SCENE.toml       a granjump standing_jump scene (read with tomllib; the values of the file are used as
#                    they stand, i.e. the scene's own fidelity: run granjump with the same one).
#   OUTDIR           receives snapshots/ (snapshots.toml + snap_NNNN.csv, the format `granjump measure
#                    --snapshots` reads), flux.csv (per-sample fluxes, outlet opening, jump estimate) and
#                    run.json (times, counts, CPU and wall time, the contact parameters YADE derived).
#   --gate-schedule  granjump's flux.csv of the same scene: the outlet opening (outlet_opening_m against
#                    time_s) is replayed, linear between samples; the snapshots start at its first sample
#                    with strict_test = 1 (granjump's start of snapshots) unless --snapshot-start is given.
#                    Without it the outlet stays closed (unless --outlet control) and --snapshot-start
#                    is required.
#   --outlet         replay (default): the schedule above; control: granjump's feedback controller of the
#                    outlet opening (standing_jump.cpp, [outlet] keys) acting on this run's own jump estimate
#                    (opens when the bore passes open_at_fraction of the chute, then holds the jump there).
#   --initial        the grains to start from, CSV id,r,x,z,vx,vz,wy (`granjump simulate --scene S
#                    --write-initial FILE --steps 0` writes the same reservoir lattice granjump starts from);
#                    without it the lattice is rebuilt here with the recipe of lib/src/dem/standing_jump.cpp
#                    (reservoir_grains) but other random draws.
#
# What is the same as granjump (lib/src/dem/engine.cpp, standing_jump.cpp):
#   - frame: the chute frame (x down the slope, z normal to the base), gravity (g sin zeta, 0, -g cos zeta);
#     2-D = spheres with blockedDOFs 'yXZ', mass 4/3 pi r^3 rho_p, I = 0.4 m r^2.
#   - contact law: ViscElMat with young = E, poisson = kt_over_kn: YADE's Ip2_ViscElMat_ViscElMat_ViscElPhys
#     gives k_n = 2 E R1 R2/(R1 + R2) (= E d/2, paper sec. 2.1) and k_t = 0.3 k_n for a grain pair and
#     k_n = E r (a grain of the same radius in series) against a box, as granjump does; the dashpot c_n is
#     solved per pair from its reduced mass for a restitution en, and YADE's en is the restitution of the
#     collision whose attractive force is clipped. granjump's "classic" damping ratio beta (from e without the
#     clip) rebounds, clipped, with e_c = clamped_restitution(beta) (lib/src/dem/scene.cpp), so YADE gets
#     en = e_c: both give the same c_n = 2 beta sqrt(m_eff k_n) for every pair and wall (checked at run time,
#     written to run.json). No tangential dashpot (et = 1). Coulomb cap: YADE takes the smaller friction
#     angle of the two materials: grains mu, base mu_b, back wall and gates mu_w (all <= mu).
#   - walls: base z = 0 (a fixed box below it), back wall x = 0, reservoir gate x = reservoir width (closed
#     during settle_steps, then raised to the gate opening H), outlet gate at x = chute length: fixed boxes
#     whose face is on granjump's plate line, 1 cm thick, on the downstream side of the line.
#   - grains past the outlet removed every flux_every_steps steps; the reservoir refilled at those samples
#     with as many grains as left it, at free top slots above the local top of the pile, lowest first
#     (granjump's slot grid, its 0.5 m/s falling test, radii d/2 (1 +- size_spread)).
#   - checked against YADE's Law2_ScGeom_ViscElPhys_Basic (data/validation/results/yade/collision_check.py,
#     head-on impacts): the normal force is clipped at 0 as granjump's, the Coulomb cap is mu times that
#     clipped force as granjump's, the dashpot acts on the velocity half a step behind as in granjump's
#     velocity Verlet (the same algebra as YADE's leapfrog), so at the scenes' dt = 3e-4 s the effective
#     restitution is the same in both: 0.570 grain-grain, 0.565 grain-wall (e_c = 0.550 at dt -> 0; a
#     replica of granjump's step gives 0.5701 and 0.5652). YADE's Ip2 solves c_n from en within 0.1 %.
# What differs: granjump's plates are lines of zero thickness (a grain under a gate touches its lower edge
# as a point; here the box corner); granjump's tangential spring is projected onto the tangent plane, YADE
# rotates it with the contact; YADE's lever arms (relative velocity at the contact, torques) are the
# contact point, r - overlap/2, granjump's the radius r (a static estimate of the overlap is 0.1-0.5 % of d
# under the 0.2 m flow, 2-4 % at the bottom of the reservoir, with k_n = E r = 2e4 N/m); the refill's
# radii and the rebuilt lattice (without --initial) are other random draws; the replayed outlet gate does
# not react to this run's jump (the "never lower the gate onto grains" rule of granjump is in the schedule
# already, for granjump's grains); --outlet control runs granjump's controller instead, but the snapshot
# start stays the one given (granjump's), not this run's own steady-state test.
import csv
import json
import math
import os
import random
import resource
import sys
import time
import tomllib

import numpy as np

try:
    from yade.config import version as yade_version
except ImportError:
    yade_version = "unknown"


def die(msg):
    print("yade_standing_jump.py: " + msg, file=sys.stderr)
    sys.exit(2)


args = sys.argv[1:]
opts = {"--gate-schedule": None, "--initial": None, "--snapshot-start": None, "--end-after": None,
        "--outlet": "replay"}
pos_args = []
i = 0
while i < len(args):
    if args[i] in opts:
        if i + 1 >= len(args):
            die("%s needs a value" % args[i])
        opts[args[i]] = args[i + 1]
        i += 2
    elif args[i].startswith("--"):
        die("unknown option %r; valid: %s" % (args[i], ", ".join(opts)))
    else:
        pos_args.append(args[i])
        i += 1
if len(pos_args) != 2:
    die("usage: yade -n -x yade_standing_jump.py SCENE.toml OUTDIR [--gate-schedule FLUX.csv] "
        "[--initial GRAINS.csv] [--snapshot-start T_S] [--end-after T_S] [--outlet replay|control]")
scene_path, outdir = pos_args
try:
    with open(scene_path, "rb") as f:
        sc = tomllib.load(f)
except (OSError, tomllib.TOMLDecodeError) as e:
    die("%s: %s" % (scene_path, e))


def key(table, name, default=None):
    v = sc.get(table, {}).get(name, default)
    if v is None:
        die("%s: missing key '%s.%s'" % (scene_path, table, name))
    return v


if key("scene", "kind") != "standing_jump":
    die("%s: scene.kind is '%s', not 'standing_jump'" % (scene_path, key("scene", "kind")))
if key("scene", "dim") != "2d":
    die("%s: scene.dim is '%s'; this script runs the 2-D scene only" % (scene_path, key("scene", "dim")))
slope = float(key("scene", "slope_deg"))          # deg
L_chute = float(key("chute", "length_m"))          # m, back wall at x = 0 to the outlet gate
d = float(key("grains", "d_m"))                    # m
spread = float(key("grains", "size_spread"))
rho = float(key("grains", "rho_p"))                # kg/m^3
mu = float(key("grains", "mu"))
e = float(key("grains", "e"))
if "kn_n_m" in sc.get("grains", {}):
    die("%s: grains.kn_n_m (a fixed k_n) is not mapped here; the validation scenes give E_pa" % scene_path)
E = float(key("grains", "E_pa"))                   # Pa (k_n = E d/2)
ktk = float(key("grains", "kt_over_kn"))
damping = sc.get("grains", {}).get("damping", "classic")
mu_b = float(key("base", "mu_b"))
mu_w = float(key("walls", "mu_w", 0.0))
x_gate = float(key("reservoir", "width_m"))        # m
H = float(key("reservoir", "gate_opening_m"))      # m
fill_h = float(key("reservoir", "fill_height_m"))  # m
dt = float(key("run", "dt_s"))                     # s
settle_steps = int(key("run", "settle_steps"))
every = int(key("steady", "flux_every_steps", 30))       # granjump defaults (dem/scene.h)
n_snap = int(key("output", "snapshots", 10))
snap_dt = float(key("output", "snapshot_interval_s", 0.3))  # s
init = sc.get("init", {})

# --- damping: YADE's en for granjump's damping ratio (see the header) ---------------------------------
def clamped_restitution(beta):  # restitution of a linear spring-dashpot collision, force clipped at 0
    if beta <= 0:
        return 1.0
    if beta >= 1:
        return 0.0
    wd = math.sqrt(1 - beta * beta)
    th = math.atan2(wd, beta - 0.5 / beta)
    return -math.exp(-beta * th / wd) * (math.cos(th) - beta / wd * math.sin(th))


le = math.log(e)
beta = -le / math.sqrt(math.pi ** 2 + le * le)     # granjump "classic": e without the clip
if damping == "exact_e":
    en = e                                         # granjump solved beta so that the clipped e is e
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if clamped_restitution(mid) > e else (lo, mid)
    beta = 0.5 * (lo + hi)
elif damping == "classic":
    en = clamped_restitution(beta)
else:
    die("%s: grains.damping = '%s'; valid: classic, exact_e" % (scene_path, damping))

# --- gate schedule and snapshot times --------------------------------------------------------------------
sched_t, sched_open = None, None
snap_start = float(opts["--snapshot-start"]) if opts["--snapshot-start"] else None
if opts["--gate-schedule"]:
    ts, ops, strict_t = [], [], None
    try:
        with open(opts["--gate-schedule"], newline="") as f:
            for row in csv.DictReader(f):
                ts.append(float(row["time_s"]))
                ops.append(float(row["outlet_opening_m"]))
                if strict_t is None and row.get("strict_test") == "1":
                    strict_t = float(row["time_s"])
    except (OSError, KeyError, ValueError) as ex:
        die("%s: not a granjump flux CSV with time_s, outlet_opening_m (%s)" % (opts["--gate-schedule"], ex))
    if not ts:
        die("%s: no samples" % opts["--gate-schedule"])
    sched_t, sched_open = np.array(ts), np.array(ops)
    if snap_start is None:
        if strict_t is None:
            die("%s: no sample with strict_test = 1 (granjump took no snapshots); give --snapshot-start"
                % opts["--gate-schedule"])
        snap_start = strict_t
if snap_start is None:
    die("without --gate-schedule, --snapshot-start T_S is required")
t_end = snap_start + (n_snap - 1) * snap_dt
if opts["--end-after"]:
    t_end = min(t_end, float(opts["--end-after"]))

# --- bodies ---------------------------------------------------------------------------------------------
g = 9.81
sz, cz = math.sin(math.radians(slope)), math.cos(math.radians(slope))
grain_mat = O.materials.append(ViscElMat(young=E, poisson=ktk, en=en, et=1.0, density=rho,
                                         frictionAngle=math.atan(mu), label="grain"))
base_mat = O.materials.append(ViscElMat(young=E, poisson=ktk, en=en, et=1.0, density=rho,
                                        frictionAngle=math.atan(mu_b), label="base"))
wall_mat = O.materials.append(ViscElMat(young=E, poisson=ktk, en=en, et=1.0, density=rho,
                                        frictionAngle=math.atan(mu_w), label="wall"))
r_max = 0.5 * d * (1 + spread)
top = fill_h + 100 * d                 # m: plates reach far above the fill
T = 0.005                              # m: half thickness of the plate boxes
big = 1e12                             # kg: fixed walls, so that m_eff = m of the grain


def fixed_box(center, extents, mat):
    b = box(center=center, extents=extents, fixed=True, material=mat)
    b.state.mass = big
    return O.bodies.append(b)


base_id = fixed_box((0.5 * L_chute, 0.0, -0.05), (0.5 * L_chute + 1.0, 0.5, 0.05), base_mat)
back_id = fixed_box((-T, 0.0, 0.5 * top), (T, 0.5, 0.5 * top), wall_mat)
gate_half = 0.5 * top
gate_id = fixed_box((x_gate + T, 0.0, gate_half), (T, 0.5, gate_half), wall_mat)     # closed: down to z = 0
out_id = fixed_box((L_chute + T, 0.0, gate_half), (T, 0.5, gate_half), wall_mat)


def set_plate_low(bid, z_low):  # the plate covers z_low .. z_low + top
    O.bodies[bid].state.pos = Vector3(O.bodies[bid].state.pos[0], 0.0, z_low + gate_half)


gid_of = {}  # YADE body id -> grain id (granjump's ids for the initial grains, then a counter)


def add_grain(gid, r, x, z, vx=0.0, vz=0.0, wy=0.0):
    b = sphere((x, 0.0, z), r, material=grain_mat)
    b.state.vel = Vector3(vx, 0.0, vz)
    b.state.angVel = Vector3(0.0, wy, 0.0)
    b.state.blockedDOFs = "yXZ"
    bid = O.bodies.append(b)
    gid_of[bid] = gid
    return bid


if opts["--initial"]:
    with open(opts["--initial"], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "y" in rows[0]:
        die("%s: not a 2-D grain CSV (id,r,x,z,vx,vz,wy)" % opts["--initial"])
    for r in rows:
        add_grain(int(r["id"]), float(r["r"]), float(r["x"]), float(r["z"]), float(r["vx"]), float(r["vz"]),
                  float(r.get("wy", 0.0) or 0.0))
    next_gid = max(int(r["id"]) for r in rows) + 1
else:  # reservoir_grains of standing_jump.cpp, other random draws
    rng0 = random.Random(int(init.get("seed", 1)))
    sp, z0, jit = float(init["lattice_spacing_m"]), float(init["lowest_row_z_m"]), float(init.get("jitter_m", 0))
    vsd = float(init.get("velocity_sd_m_s", 0.0))
    dzr = sp * math.sqrt(3) / 2
    next_gid = 0
    for row in range(int(math.floor((fill_h - z0) / dzr)) + 1):
        shift = 0.5 * sp if row % 2 else 0.0
        for cx in range(int(math.floor((x_gate - shift - 2 * r_max) / sp)) + 1):
            ri = 0.5 * d * (1 + spread * rng0.uniform(-1, 1))
            add_grain(next_gid, ri, r_max + shift + cx * sp + jit * rng0.uniform(-1, 1),
                      z0 + row * dzr + jit * rng0.uniform(-1, 1), vsd * rng0.gauss(0, 1), vsd * rng0.gauss(0, 1))
            next_gid += 1
n_initial = len(gid_of)

os.makedirs(os.path.join(outdir, "snapshots"), exist_ok=True)
flux_f = open(os.path.join(outdir, "flux.csv"), "w", newline="")
flux_f.write("time_s,q1_grains,q2_grains,q1_kg_s,q2_kg_s,jump_x_m,jump_x_smooth_m,outlet_opening_m,"
             "upstream_speed_m_s,grains\n")

# --- the per-sample logic (PyRunner every `every` steps), as run_standing_jump ---------------------------
slot = 2.2 * r_max
nsx = max(1, int((x_gate - 2.5 * r_max) / slot - 0.25))
nsz = max(1, int((fill_h - r_max) / slot) + 1)
rng = random.Random(int(init.get("seed", 1)) + 0x9E3779B97F4A7C15)
mass_of = lambda r: rho * 4.0 / 3.0 * math.pi * r ** 3  # kg
st = {"gate_open": False, "pending": 0, "n_res_prev": n_initial, "m_res_prev": None, "x_smooth": L_chute,
      "snaps": [], "next_snap": snap_start, "opening": 0.0, "removed": 0, "inserted": 0, "xs_hist": [],
      "done": False, "contact_check": None}
t_sample = every * dt


def grain_arrays():
    ids = list(gid_of.keys())
    n = len(ids)
    a = np.empty((n, 7))
    for k, bid in enumerate(ids):
        s = O.bodies[bid].state
        p, v = s.pos, s.vel
        a[k] = (O.bodies[bid].shape.radius, p[0], p[2], v[0], v[2], s.angVel[1], gid_of[bid])
    return ids, a


def estimate_jump(a):  # estimate_jump of standing_jump.cpp: 2 d columns, first below half the fastest
    w = 2 * d
    nb = max(1, int((L_chute - x_gate) / w))
    sel = (a[:, 1] >= x_gate) & (a[:, 1] < L_chute)
    b = np.minimum(nb - 1, ((a[sel, 1] - x_gate) / w).astype(int))
    cnt = np.bincount(b, minlength=nb)
    sm = np.bincount(b, weights=a[sel, 3], minlength=nb)
    mean = np.where(cnt >= 3, sm / np.maximum(cnt, 1), -np.inf)
    if not np.isfinite(mean).any() or mean.max() <= 0:
        return L_chute, 0.0
    best = int(np.argmax(mean))
    umax = mean[best]
    for k in range(best + 1, nb):
        if cnt[k] >= 3 and mean[k] < 0.5 * umax:
            return x_gate + (k + 0.5) * w, umax
    return L_chute, umax


def write_snapshot(ids, a, t):
    k = len(st["snaps"])
    name = "snap_%04d.csv" % k
    with open(os.path.join(outdir, "snapshots", name), "w") as f:
        f.write("id,r,x,z,vx,vz,wy\n")
        for row in a:
            f.write("%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n" % (int(row[6]), row[0], row[1], row[2], row[3],
                                                                  row[4], row[5]))
    st["snaps"].append((name, t))


def sample():
    t = O.time
    if not st["gate_open"]:
        if O.iter >= settle_steps:
            set_plate_low(gate_id, H)
            st["gate_open"] = True
            st["gate_open_time"] = t
            collider.doSort = True
            ids, a = grain_arrays()
            st["n_res_prev"] = int((a[:, 1] < x_gate).sum())
            st["m_res_prev"] = float(sum(mass_of(r) for r in a[a[:, 1] < x_gate, 0]))
        return
    ids, a = grain_arrays()
    if st["contact_check"] is None:
        st["contact_check"] = check_contacts()
    # Q2: grains beyond the outlet, removed
    out = a[:, 1] > L_chute
    if (a[:, 1] < -d).any():
        raise RuntimeError("t = %.4g s: a grain was lost behind the back wall" % t)
    q2 = int(out.sum())
    q2_mass = float(sum(mass_of(r) for r in a[out, 0]))
    res = a[:, 1] < x_gate
    n_res = int(res.sum())
    m_res = float(sum(mass_of(r) for r in a[res, 0]))
    q1, q1_mass = st["n_res_prev"] - n_res, st["m_res_prev"] - m_res
    if t >= st["next_snap"] - 0.5 * t_sample and len(st["snaps"]) < n_snap:
        write_snapshot(ids, a[~out], t)   # granjump writes after removing the grains past the outlet
        st["next_snap"] += snap_dt
    for k in np.nonzero(out)[0]:
        O.bodies.erase(ids[k])
        del gid_of[ids[k]]
    st["removed"] += q2
    keep = ~out
    a = a[keep]
    # refill (standing_jump.cpp): as many as left the reservoir, at free slots above the local pile top
    st["pending"] += max(0, q1)
    inserted_mass = 0.0
    if st["pending"] > 0:
        inres = a[a[:, 1] < x_gate + r_max]
        slot_x = lambda sx, szi: r_max + (sx + 0.5) * slot + (szi % 2) * 0.25 * slot
        settled = inres[inres[:, 4] >= -0.5]   # grains falling faster than 0.5 m/s do not count for the top
        col_top = np.zeros(nsx)
        for sx in range(nsx):
            near = np.abs(settled[:, 1] - slot_x(sx, 0)) < slot
            if near.any():
                col_top[sx] = float((settled[near, 2] + settled[near, 0]).max())
        px, pz, pr = list(inres[:, 1]), list(inres[:, 2]), list(inres[:, 0])
        PX, PZ, PR = np.array(px), np.array(pz), np.array(pr)
        added = []
        for szi in range(nsz):
            if st["pending"] <= 0:
                break
            zs = r_max + szi * slot
            for sx in range(nsx):
                if st["pending"] <= 0:
                    break
                if zs < col_top[sx] + r_max:
                    continue
                xs = slot_x(sx, szi)
                lim = (PR + r_max) ** 2 * 1.0001
                if ((PX - xs) ** 2 + (PZ - zs) ** 2 < lim).any():
                    continue
                if any((ax - xs) ** 2 + (az - zs) ** 2 < (ar + r_max) ** 2 * 1.0001 for ax, az, ar in added):
                    continue
                r = 0.5 * d * (1 + spread * rng.uniform(-1, 1))
                add_grain(st["next_gid"], r, xs, zs)
                st["next_gid"] += 1
                added.append((xs, zs, r))
                inserted_mass += mass_of(r)
                st["pending"] -= 1
                st["inserted"] += 1
        if added:
            collider.doSort = True
        n_res += len(added)
    st["n_res_prev"], st["m_res_prev"] = n_res, m_res + inserted_mass
    xj, up = estimate_jump(a)
    st["x_smooth"] += min(1.0, t_sample / 0.3) * (xj - st["x_smooth"])
    st["xs_hist"].append((t, st["x_smooth"]))
    if outlet_mode == "control":
        opening = control_outlet(a, t, xj < L_chute)
    else:  # replayed schedule, linear between granjump's samples
        opening = float(np.interp(t, sched_t, sched_open)) if sched_t is not None else 0.0
    if opening != st["opening"]:
        set_plate_low(out_id, opening)
        st["opening"] = opening
        collider.doSort = True
    flux_f.write("%.6f,%d,%d,%.6g,%.6g,%.4f,%.4f,%.5f,%.4f,%d\n" % (t, q1, q2, q1_mass / t_sample,
                                                                   q2_mass / t_sample, xj, st["x_smooth"],
                                                                   opening, up, len(gid_of)))
    st["grains_max"] = max(st.get("grains_max", 0), len(gid_of))
    if len(st["snaps"]) >= n_snap or t >= t_end + 0.5 * t_sample:
        st["done"] = True
        O.pause()


def control_outlet(a, t, found):  # granjump's outlet controller (standing_jump.cpp), on this run's jump
    c = st["ctl"]
    if c["phase"] == "bore":
        if st["x_smooth"] <= c["x_target"] and found:
            c["phase"], c["opened_at"], c["x_target"], c["last_t"] = "control", t, st["x_smooth"], t
            st["outlet_open_time"] = t
            return oc_initial
        return 0.0
    if t - c["last_t"] >= oc_interval - 0.5 * t_sample:
        hist = [p for p in st["xs_hist"] if p[0] >= t - drift_window]
        v_jump = 0.0
        if len(hist) >= 2:
            p0, p1 = hist[len(hist) - 10 if len(hist) > 10 else 0], hist[-1]
            if p1[0] > p0[0]:
                v_jump = (p1[1] - p0[1]) / (p1[0] - p0[0])
        rate = H / (L_chute - x_gate) * (oc_gain_x * (c["x_target"] - st["x_smooth"]) - oc_gain_v * v_jump)
        c["rate"] = min(0.2, max(-0.2, rate))   # m/s: granjump's largest gate speed
        c["last_t"] = t
    op = st["opening"]
    nxt = min(oc_max, max(0.0, op + c["rate"] * t_sample))
    if nxt < op and oc_lowering == "clear":  # outlet.lowering = clear: never onto grains passing under it
        under = (np.abs(a[:, 1] - L_chute) < a[:, 0]) & (a[:, 2] < op)
        topz = float((a[under, 2] + a[under, 0]).max()) if under.any() else 0.0
        nxt = max(nxt, min(op, topz))
    return nxt


def check_contacts():  # the pair and wall parameters YADE derived, against granjump's formulas
    worst, n = 0.0, 0
    for I in O.interactions:
        if not I.isReal:
            continue
        b1, b2 = O.bodies[I.id1], O.bodies[I.id2]
        s1 = isinstance(b1.shape, Sphere)
        s2 = isinstance(b2.shape, Sphere)
        if s1 and s2:
            r1, r2 = b1.shape.radius, b2.shape.radius
            kn = 2 * E * r1 * r2 / (r1 + r2)
            meff = 1.0 / (1.0 / b1.state.mass + 1.0 / b2.state.mass)
        else:
            sph = b1 if s1 else b2
            kn = E * sph.shape.radius
            meff = sph.state.mass
        cn = 2 * beta * math.sqrt(meff * kn)
        for got, want in ((I.phys.kn, kn), (I.phys.ks, ktk * kn), (I.phys.cn, cn)):
            worst = max(worst, abs(got - want) / want)
        n += 1
    return {"contacts_checked": n, "max_rel_diff_kn_ks_cn": worst}


st["next_gid"] = next_gid
outlet_mode = opts["--outlet"]
if outlet_mode not in ("replay", "control"):
    die("--outlet '%s'; valid: replay (granjump's schedule, needs --gate-schedule) or control" % outlet_mode)
if outlet_mode == "replay" and sched_t is None:
    outlet_mode = "closed"
oc = sc.get("outlet", {})
oc_initial, oc_max = float(oc.get("initial_opening_m", 0.0)), float(oc.get("max_opening_m", 1e9))  # m
oc_gain_x, oc_gain_v = float(oc.get("gain_position_per_s", 0.0)), float(oc.get("gain_velocity", 0.0))
oc_interval = float(oc.get("controller_interval_s", 0.0))  # s
oc_lowering = str(oc.get("lowering", "clear"))  # granjump's outlet.lowering: clear (default) or push
if oc_lowering not in ("clear", "push"):
    sys.exit("outlet.lowering = %r: expected 'clear' or 'push'" % oc_lowering)
drift_window = float(key("steady", "drift_window_s", 3.0))  # s (granjump default 3)
st["ctl"] = {"phase": "bore", "x_target": x_gate + float(oc.get("open_at_fraction", 0.5)) * (L_chute - x_gate),
             "rate": 0.0, "last_t": -1.0}
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], label="collider"),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
    NewtonIntegrator(damping=0.0, gravity=(g * sz, 0.0, -g * cz)),
    PyRunner(command="sample()", iterPeriod=every, label="sampler"),
]
O.dt = dt

cpu0 = resource.getrusage(resource.RUSAGE_SELF)
wall0 = time.time()
last_print = wall0
while not st["done"]:
    O.run(100 * every, True)
    if time.time() - last_print > 30:
        last_print = time.time()
        flux_f.flush()  # a run stopped early keeps its time series
        print("t = %.2f s, %d grains, outlet %.3f m, jump %.2f m" % (O.time, len(gid_of), st["opening"],
                                                                     st["x_smooth"]), flush=True)
wall = time.time() - wall0
cpu1 = resource.getrusage(resource.RUSAGE_SELF)
flux_f.close()

with open(os.path.join(outdir, "snapshots", "snapshots.toml"), "w") as f:
    f.write('format = "granjump-snapshots-1"\ndim = "2d"\nslope_deg = %.17g\nd_m = %.17g\nrho_p = %.17g\n'
            'chute_length_m = %.17g\nignore_x_below_m = %.17g\nengine = "yade"\n'
            % (slope, d, rho, L_chute, x_gate))
    for name, t in st["snaps"]:
        f.write('\n[[snapshot]]\nfile = "%s"\ntime_s = %.17g\n' % (name, t))

hist = [x for (t, x) in st["xs_hist"] if t >= snap_start - 1e-9]
run = {
    "engine": "yade", "yade_version": yade_version, "scene": scene_path, "initial": opts["--initial"],
    "gate_schedule": opts["--gate-schedule"], "outlet": outlet_mode,
    "outlet_open_s": st.get("outlet_open_time"),
    "en_yade": en, "beta": beta, "contact_check": st["contact_check"],
    "times": {"gate_open_s": st.get("gate_open_time"), "snapshot_start_s": snap_start, "end_s": O.time},
    "grains": {"initial": n_initial, "end": len(gid_of), "max": st.get("grains_max", 0),
               "inserted": st["inserted"], "removed": st["removed"]},
    "snapshots": len(st["snaps"]),
    "jump_x_smooth_during_snapshots_m": {"min": min(hist), "max": max(hist)} if hist else None,
    "jump_x_smooth_end_m": st["x_smooth"],
    "performance": {"wall_s": wall, "cpu_user_s": cpu1.ru_utime - cpu0.ru_utime,
                    "cpu_sys_s": cpu1.ru_stime - cpu0.ru_stime, "steps": O.iter, "threads": O.numThreads},
}
with open(os.path.join(outdir, "run.json"), "w") as f:
    json.dump(run, f, indent=2)
    f.write("\n")
print(json.dumps(run, indent=2), flush=True)
sys.exit(0)
