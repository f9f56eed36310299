# YADE's normal contact law against granjump's for the 2-D validation scenes (e = 0.5, classic damping, E = 1e6 Pa,
# d = 4 cm): head-on sphere-sphere and sphere-box impacts in YADE (ViscElMat with en = e_c, as
# tests/peers/yade_standing_jump.py sets it), and the same impact with granjump's step (engine.cpp: half kick,
# drift, forces with the half-step velocity, half kick; force clipped at 0) replicated here in Python.
#   yade -n -x collision_check.py [DT_S]      (default 1e-6 s; the scenes' dt is 3e-4 s)
import math, sys, builtins
E, r, rho, e = 1e6, 0.02, 2500.0, 0.5            # Pa, m, kg/m^3, the scenes' values (d = 4 cm)
le = math.log(e); beta = -le / math.sqrt(math.pi ** 2 + le * le)   # granjump "classic"
def cr(b):  # restitution with the attractive force clipped (yade_standing_jump.py, granjump scene.cpp)
    wd = math.sqrt(1 - b * b); th = math.atan2(wd, b - 0.5 / b)
    return -math.exp(-b * th / wd) * (math.cos(th) - b / wd * math.sin(th))
en = cr(beta)
m1 = rho * 4 / 3 * math.pi * r ** 3
for kind in ("sphere-sphere", "sphere-box"):
    O.reset()
    mat = O.materials.append(ViscElMat(young=E, poisson=0.3, en=en, et=1.0, density=rho, frictionAngle=0.2))
    a = O.bodies.append(sphere((0, 0, 0), r, material=mat))
    if kind == "sphere-sphere":
        b = O.bodies.append(sphere((2 * r + 1e-6, 0, 0), r, material=mat)); O.bodies[b].state.vel = Vector3(-1, 0, 0)
        meff = 0.5 * m1
    else:
        bx = box(center=(r + 1e-6 + 0.05, 0, 0), extents=(0.05, 0.5, 0.5), fixed=True, material=mat)
        bx.state.mass = 1e12; b = O.bodies.append(bx); meff = m1
    O.bodies[a].state.vel = Vector3(1, 0, 0)
    st = {}
    def chk():
        for I in O.interactions:
            if I.isReal: st["cn"], st["kn"] = I.phys.cn, I.phys.kn
    builtins.chk = chk
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                                 [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
                 NewtonIntegrator(damping=0, gravity=(0, 0, 0)), PyRunner(command="chk()", iterPeriod=1)]
    O.dt = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-6
    dt = O.dt
    O.run(int(0.02 / O.dt), True)
    # granjump's step on the same impact (relative coordinate: gap 1e-6 m, approach 2 or 1 m/s) [m, m/s]
    kn_g, me = E * r, meff
    cn_g = 2 * math.sqrt(me * kn_g) * beta
    s_, v_ = 1e-6, -2.0 if kind == "sphere-sphere" else -1.0
    v0 = -v_
    acc = lambda s_, v_: max(kn_g * (-s_) - cn_g * v_, 0.0) / me if s_ < 0 else 0.0
    a_ = acc(s_, v_)
    for _ in range(int(0.02 / dt)):
        v_ += 0.5 * dt * a_; s_ += dt * v_; a_ = acc(s_, v_); v_ += 0.5 * dt * a_
    e_gj = v_ / v0
    vrel = O.bodies[a].state.vel[0] - (O.bodies[b].state.vel[0] if kind == "sphere-sphere" else 0.0)
    print("%s: k_n %.4g N/m (E r = %.4g), damping ratio of YADE's c_n %.4f (granjump beta %.4f), "
          "restitution %.4f (granjump's step %.4f; clipped-force e_c %.4f, unclipped %.4f), dt %g s" % (kind, st["kn"], E * r,
          st["cn"] / (2 * math.sqrt(meff * st["kn"])), beta, -vrel / 2 if kind == "sphere-sphere" else -vrel, e_gj, en, e, dt), flush=True)
sys.exit(0)
