# YADE script for the granjump benchmark scene examples/scenes/uniform-chute-2d.toml (issue 4): a 2-D
# chute periodic along x (4 m = 100 d), flat base at z = 0, the 2000 spheres of granjump's initial grain
# CSV, zeta = 24 deg, 5000 settling steps then 20000 timed steps at dt = 3e-4 s.
#
#   yade -n -x uniform_chute_2d_yade.py GRAINS.csv [key=value ...]    (-jN for N OpenMP threads)
# keys (defaults = the scene): length_m=4 kn=2e4 kt_over_kn=0.3 e=0.5 mu=0.54 mu_b=0.24 rho=2500
#   d=0.04 dt=3e-4 slope_deg=24 settle=5000 steps=20000
# YADE is not needed by granjump's build or tests: install it only to run this benchmark
# (Debian: apt-get install yade). Run by run_uniform_chute.sh.
#
# Frame: YADE runs in the chute frame itself (x down the slope, z normal to the base); 2-D = spheres with
# blockedDOFs 'yXZ' (translate in x and z, rotate about y only). Mass 4/3 pi r^3 rho, I = 0.4 m r^2.
#
# Contact law (granjump's, dem/engine.h): ViscElMat given k_n, k_s, c_n directly (Ip2_ViscElMat_...
# combines two materials in series, so each material gets twice the pair value). k_n = 2e4 N/m for
# every pair, k_s = 0.3 k_n, no tangential dashpot, Coulomb cap tan(min(phi_1, phi_2)) |F_n|, attractive
# normal force clipped to zero (Law2_ScGeom_ViscElPhys_Basic). The dashpot c_n is absolute in YADE, so
# e = 0.5 holds exactly for a pair of mean-size grains (m_eff = m/2) and for a mean grain on the base
# (m_eff = m, via the base material's own c_n); other pairs rebound slightly differently.
# Base: a fixed box much longer than the period (a utils.wall inside a periodic cell hangs), with the
# collider told allowBiggerThanPeriod=True and sortAxis=2 (along x, contacts with it would be missed).
import csv
import math
import sys
import time

args = sys.argv[1:]
if not args:
    print("usage: yade -n -x uniform_chute_2d_yade.py GRAINS.csv [key=value ...]")
    sys.exit(2)
grains_csv = args[0]
p = dict(length_m=4.0, kn=2.0e4, kt_over_kn=0.3, e=0.5, mu=0.54, mu_b=0.24, rho=2500.0, d=0.04,
         dt=3.0e-4, slope_deg=24.0, settle=5000, steps=20000)
for a in args[1:]:
    k, _, v = a.partition("=")
    if k not in p:
        print("unknown key %r; valid keys: %s" % (k, ", ".join(sorted(p))))
        sys.exit(2)
    p[k] = type(p[k])(float(v)) if isinstance(p[k], float) else int(v)

kn, kt = p["kn"], p["kt_over_kn"] * p["kn"]
zeta = -math.log(p["e"]) / math.sqrt(math.pi ** 2 + math.log(p["e"]) ** 2)   # damping ratio for e
m_mean = p["rho"] * 4.0 / 3.0 * math.pi * (p["d"] / 2) ** 3                  # kg
cn_pair = 2 * zeta * math.sqrt(kn * m_mean / 2)    # N s/m, mean pair (m_eff = m/2)
cn_wall = 2 * zeta * math.sqrt(kn * m_mean)        # N s/m, mean grain on the base (m_eff = m)
# series combination per material: grain-grain = half of the grain material's value; grain-base =
# g b / (g + b), so the base material's value b solves that for the wanted pair value.
series_partner = lambda mine, want: mine * want / (mine - want)
grain_mat = O.materials.append(ViscElMat(kn=2 * kn, ks=2 * kt, cn=2 * cn_pair, cs=0.0, density=p["rho"],
                                         frictionAngle=math.atan(p["mu"])))
base_mat = O.materials.append(ViscElMat(kn=2 * kn, ks=2 * kt, cn=series_partner(2 * cn_pair, cn_wall),
                                        cs=0.0, density=p["rho"], frictionAngle=math.atan(p["mu_b"])))

L = p["length_m"]
O.periodic = True
O.cell.setBox(L, 1.0, 50.0)   # y: far wider than a grain (no self-images); z: room above the flow
with open(grains_csv, newline="") as f:
    rows = list(csv.DictReader(f))
if "y" in rows[0]:
    print("%s: a 3-D grain file; this script is the 2-D scene" % grains_csv)
    sys.exit(2)
for r in rows:
    b = sphere((float(r["x"]) % L, 0.5, float(r["z"])), float(r["r"]), material=grain_mat)
    b.state.vel = Vector3(float(r["vx"]), 0.0, float(r["vz"]))
    b.state.angVel = Vector3(0.0, float(r["wy"]), 0.0)
    b.state.blockedDOFs = "yXZ"
    O.bodies.append(b)
n_grains = len(rows)
O.bodies.append(box(center=(L / 2, 0.5, -0.05), extents=(50 * L, 0.5, 0.05), fixed=True, material=base_mat))

g = 9.81
s, c = math.sin(math.radians(p["slope_deg"])), math.cos(math.radians(p["slope_deg"]))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()], allowBiggerThanPeriod=True, sortAxis=2),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
    NewtonIntegrator(damping=0.0, gravity=(g * s, 0.0, -g * c)),
]
O.dt = p["dt"]


def mean_vx():
    return sum(b.state.vel[0] for b in O.bodies if isinstance(b.shape, Sphere)) / n_grains


def mean_z():
    return sum(b.state.pos[2] for b in O.bodies if isinstance(b.shape, Sphere)) / n_grains


O.run(p["settle"], True)
t0 = time.time()
O.run(p["steps"], True)
wall = time.time() - t0
print("GRANJUMP_PEER engine=yade threads=%d atoms=%d steps=%d time_s=%.6f wall_s=%.4f "
      "particle_steps_per_second=%.6g mean_velocity_m_s=%.9g mean_height_m=%.9g"
      % (O.numThreads, n_grains, p["steps"], O.time, wall, n_grains * p["steps"] / wall, mean_vx(), mean_z()))
sys.stdout.flush()
