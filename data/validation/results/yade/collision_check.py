# YADE's normal contact law for granjump's 2-D scenes (e = 0.5, classic damping): head-on sphere-sphere and
# sphere-box impacts at dt = 1e-6 s; prints YADE's c_n as a damping ratio and the measured restitution.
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
    O.dt = 1e-6
    O.run(20000, True)
    vrel = O.bodies[a].state.vel[0] - (O.bodies[b].state.vel[0] if kind == "sphere-sphere" else 0.0)
    print("%s: k_n %.4g N/m (E r = %.4g), damping ratio of YADE's c_n %.4f (granjump beta %.4f), "
          "restitution %.4f (clipped-force e_c %.4f, unclipped %.4f)" % (kind, st["kn"], E * r,
          st["cn"] / (2 * math.sqrt(meff * st["kn"])), beta, -vrel / 2 if kind == "sphere-sphere" else -vrel, en, e), flush=True)
sys.exit(0)
