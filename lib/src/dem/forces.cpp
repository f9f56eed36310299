// dem/forces: the force passes. Contract: pair_pass(b) evaluates the contact law (contact_law.h) for block b's
// neighbour-list rows into b's own force buffers, each pair once with opposite forces and the torques on both;
// grain_pass(b) sums the buffers at b's grains in block order, adds the base and plate contacts and gravity, stores
// the forces, and with `kick` does velocity Verlet's second half kick. Partial results (largest overlap, contacts,
// dissipated work) go to fpart[par][b]; finish_forces combines them in block order. Which data each pass may touch:
// threading.h.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine_impl.h"
#include "granjump/core/errors.h"

namespace granjump::dem {

// Grain-grain contacts of block b's rows into b's own force buffers (each pair once; forces on both grains).
template <int D, bool PX, bool FR, bool BUD>
void Engine::Impl::pair_pass(int b, int par) {
  const double Lx = cfg.length_x_m, Ly = cfg.width_y_m;
  const double dt = cfg.dt_s;
  const ContactLaw L = law;
  const double mu = L.mu;
  auto& B = buf[b];
  double* bfx = B[0].data();
  double* bfy = B[1].data();
  double* bfz = B[2].data();
  double* btx = B[3].data();
  double* bty = B[4].data();
  double* btz = B[5].data();
  {  // zero the chunks this block's rows touch
    const std::size_t n = g.size();
    for (std::size_t k = bc_start[b]; k < bc_start[b + 1]; ++k) {
      const std::size_t c = block_chunks[k];
      const std::size_t a = c << chunk_shift, e = std::min(n, a + (std::size_t{1} << chunk_shift));
      for (std::size_t i = a; i < e; ++i) {
        bfx[i] = 0, bfz[i] = 0, bty[i] = 0;
        if constexpr (D == 3) bfy[i] = 0, btx[i] = 0, btz[i] = 0;
      }
    }
  }
  double max_ov = 0, diss = 0;
  std::int64_t worst_id = -1;
  if constexpr (BUD) records[b].clear();
  std::size_t ncontact = 0;
  const GrainView<D> gv(g);
  const double* R = g.r.data();
  int* row_nc = row_contacts.data();
  auto add_f = [&](std::size_t i, V<D> f) {
    bfx[i] += f.x, bfz[i] += f.z;
    if constexpr (D == 3) bfy[i] += f.y;
  };
  auto add_t = [&](std::size_t i, W<D> w) {
    if constexpr (D == 2)
      bty[i] += w.y;
    else
      btx[i] += w.x, bty[i] += w.y, btz[i] += w.z;
  };
  for (std::size_t i = blk[b]; i < blk[b + 1]; ++i) {
    const V<D> pi_ = gv.pos(i);
    const double ri = R[i];
    const std::size_t nc_before = ncontact;
    assert(row_start[i] == row_start[i + 1] || block_touches(b, i >> chunk_shift));  // threading.h: writes
    for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(nbr[k]);
      assert(block_touches(b, j >> chunk_shift));  // b adds to j's chunk only if its grain pass waits for b
      V<D> d = pi_ - gv.pos(j);
      if constexpr (PX) {
        if (d.x > 0.5 * Lx)
          d.x -= Lx;
        else if (d.x < -0.5 * Lx)
          d.x += Lx;
      }
      if constexpr (D == 3) {
        if (d.y > 0.5 * Ly)
          d.y -= Ly;
        else if (d.y < -0.5 * Ly)
          d.y += Ly;
      }
      const double rs = ri + R[j];
      const double r2 = dot(d, d);
      if (r2 >= rs * rs) {
        if constexpr (FR) {
          hx[k] = 0, hz[k] = 0;
          if constexpr (D == 3) hy[k] = 0;
        }
        continue;
      }
      ++ncontact;
      const double dist = std::sqrt(r2);
      const double delta = rs - dist;  // overlap [m]
      if (delta > max_ov) max_ov = delta, worst_id = g.id[i];
      const V<D> nrm = (1.0 / dist) * d;  // from j to i
      const double inv_sum = inv_m[i] + inv_m[j];  // 0: two kinematic grains (their masses then, for a finite law)
      const double meff = inv_sum > 0 ? 1.0 / inv_sum : mass[i] * mass[j] / (mass[i] + mass[j]);
      const double kn = L.pair_stiffness(ri, R[j]);  // series k_n (sec. 2.1)
      const double cn = L.damping(meff, kn);         // dashpot from e
      const V<D> vrel = gv.vel(i) - gv.vel(j);
      const double vn = dot(vrel, nrm);
      const double fn = ContactLaw::normal_force(kn, cn, delta, vn);  // [N], repulsive positive
      if constexpr (BUD) diss += ContactLaw::dashpot_work(fn, kn, cn, delta, vn, dt);
      V<D> F = fn * nrm;
      if constexpr (FR) {
        const V<D> vt0 = vrel - vn * nrm;
        const V<D> vt = vt0 - cross(ri * gv.omg(i) + R[j] * gv.omg(j), nrm);
        V<D> xi;
        if constexpr (D == 2)
          xi = V<2>{hx[k], hz[k]};
        else
          xi = V<3>{hx[k], hy[k], hz[k]};
        const V<D> Ft = ContactLaw::tangential_force<BUD>(xi, vt, nrm, dt, L.tangential_stiffness(kn), mu * fn, &diss);
        hx[k] = xi.x, hz[k] = xi.z;
        if constexpr (D == 3) hy[k] = xi.y;
        F = F + Ft;
        if constexpr (BUD)
          records[b].push_back(contact_record<D>(g.id[i], g.id[j], fn, std::sqrt(dot(Ft, Ft)), mu, F, d));
        const W<D> tq = cross_nf(nrm, Ft);
        add_t(i, (-ri) * tq);
        add_t(j, (-R[j]) * tq);
      } else if constexpr (BUD) {
        records[b].push_back(contact_record<D>(g.id[i], g.id[j], fn, 0.0, 0.0, F, d));
      }
      add_f(i, F);
      add_f(j, (-1.0) * F);
    }
    row_nc[i] = static_cast<int>(ncontact - nc_before);
  }
  Part& P = fpart[par][b];
  P.max_ov = max_ov, P.worst_id = worst_id, P.diss = diss, P.contacts = ncontact;
}

// Grains of block b (after every pair_pass): the buffers summed in block order, then walls and gravity (per
// grain: deterministic), and with `kick` the second half kick of velocity Verlet.
template <int D, bool PX, bool FR, bool BUD>
void Engine::Impl::grain_pass(int b, bool kick, int par) {
  const double hdt = 0.5 * cfg.dt_s;
  const double dt = cfg.dt_s;
  const ContactLaw L = law;
  const double mu_b = cfg.mu_b, mu_w = cfg.mu_w;
  const std::size_t np = plates.size();
  Part& P = fpart[par][b];
  double max_ov = P.max_ov, diss = P.diss;  // continued from this block's pair pass
  std::int64_t worst_id = P.worst_id;
  const GrainView<D> gv(g);
  const double* X = gv.x;
  const double* Z = gv.z;
  const double* R = g.r.data();
  const std::size_t lo = blk[b], hi = blk[b + 1];
  assert(deps_cover(b));            // threading.h: every block adding to these grains was waited for (wait_pairs)
  const double* bp[max_blocks][6];  // the blocks' force buffers
  for (int u = 0; u < nblk; ++u)
    for (int c = 0; c < 6; ++c) bp[u][c] = buf[u][c].data();
  const std::uint32_t* cb = chunk_blocks.data();
  const std::size_t* cbs = cb_start.data();
  for (std::size_t i = lo; i < hi; ++i) {
    double sx = 0, sy = 0, sz = 0, qx = 0, qy = 0, qz = 0;
    const std::size_t c = i >> chunk_shift;
    for (std::size_t k = cbs[c]; k < cbs[c + 1]; ++k) {  // the blocks whose rows add to this chunk, in order
      const double* const* bu = bp[cb[k]];
      sx += bu[0][i], sz += bu[2][i], qy += bu[4][i];
      if constexpr (D == 3) sy += bu[1][i], qx += bu[3][i], qz += bu[5][i];
    }
    const double m = mass[i], ri = R[i];
    sx += m * gx, sz += m * gz;  // gravity in the chute frame
    // (dist: centre to contact point [m], the record's branch vector dist * nrm)
    auto wall = [&](V<D> nrm, double delta, double dist, double kn, double mu_wall, double& h0, double& h1, double& h2,
                    std::int64_t wall_id) {
      // grain-wall contact: the same law, the grain's own mass as effective mass
      const double cn = L.damping(m, kn);
      const V<D> vrel = gv.vel(i);
      const double vn = dot(vrel, nrm);
      const double fn = ContactLaw::normal_force(kn, cn, delta, vn);
      if constexpr (BUD) diss += ContactLaw::dashpot_work(fn, kn, cn, delta, vn, dt);
      V<D> F = fn * nrm;
      const V<D> vt = vrel - vn * nrm - cross(ri * gv.omg(i), nrm);
      V<D> xi;
      if constexpr (D == 2)
        xi = V<2>{h0, h2};
      else
        xi = V<3>{h0, h1, h2};
      const V<D> Ft =
          ContactLaw::tangential_force<BUD>(xi, vt, nrm, dt, L.tangential_stiffness(kn), mu_wall * fn, &diss);
      h0 = xi.x, h2 = xi.z;
      if constexpr (D == 3) h1 = xi.y;
      F = F + Ft;
      if constexpr (BUD)
        records[b].push_back(contact_record<D>(g.id[i], wall_id, fn, std::sqrt(dot(Ft, Ft)), mu_wall, F, dist * nrm));
      const W<D> tq = (-ri) * cross_nf(nrm, Ft);
      sx += F.x, sz += F.z;
      if constexpr (D == 3)
        sy += F.y, qx += tq.x, qy += tq.y, qz += tq.z;
      else
        qy += tq.y;
    };
    const double kw = L.wall_stiffness(ri);  // wall = a grain of the same radius in series (E d_i/2)
    if (cfg.base && Z[i] < ri) {
      V<D> nb;
      nb.z = 1.0;
      if (ri - Z[i] > max_ov) max_ov = ri - Z[i], worst_id = g.id[i];
      wall(nb, ri - Z[i], Z[i], kw, mu_b, bhx[i], bhy[i], bhz[i], -1);
    } else {
      bhx[i] = bhy[i] = bhz[i] = 0;
    }
    for (std::size_t p = 0; p < np; ++p) {
      const double px = plates[p].x_m, pz = std::max(Z[i], plates[p].z_low_m);
      const double ddx = X[i] - px, ddz = Z[i] - pz;
      const double r2 = ddx * ddx + ddz * ddz;
      if (r2 >= ri * ri || r2 == 0) {
        phx[p][i] = phy[p][i] = phz[p][i] = 0;
        continue;
      }
      const double dist = std::sqrt(r2);
      V<D> nw;
      nw.x = ddx / dist, nw.z = ddz / dist;
      if (ri - dist > max_ov) max_ov = ri - dist, worst_id = g.id[i];
      wall(nw, ri - dist, dist, kw, mu_w, phx[p][i], phy[p][i], phz[p][i], -2 - static_cast<std::int64_t>(p));
    }
    fx[i] = sx, fz[i] = sz, ty[i] = qy;
    if constexpr (D == 3) fy[i] = sy, tx[i] = qx, tz[i] = qz;
    if (kick) {  // second half kick of velocity Verlet
      g.vx[i] += hdt * sx * inv_m[i], g.vz[i] += hdt * sz * inv_m[i], g.wy[i] += hdt * qy * inv_I[i];
      if constexpr (D == 3)
        g.vy[i] += hdt * sy * inv_m[i], g.wx[i] += hdt * qx * inv_I[i], g.wz[i] += hdt * qz * inv_I[i];
    }
  }
  P.max_ov = max_ov, P.worst_id = worst_id, P.diss = diss;
}

bool Engine::Impl::overlap_exceeded(int par) const {
  double mo = 0;
  for (int b = 0; b < nblk; ++b) mo = std::max(mo, fpart[par][b].max_ov);
  return mo / cfg.grains.d_m > cfg.max_overlap_over_d;
}

template <bool BUD>
void Engine::Impl::finish_forces(int par) {
  const Part* part = fpart[par];
  double mo = 0;
  std::size_t nc = 0;
  std::int64_t worst = -1;
  for (int b = 0; b < nblk; ++b) {
    if (part[b].max_ov > mo) mo = part[b].max_ov, worst = part[b].worst_id;
    nc += part[b].contacts;
    if constexpr (BUD)
      if (budget_on) bud.dissipated_j += part[b].diss;  // (not while only contacts are recorded)
  }
  const double ov = mo / cfg.grains.d_m;
  stats.max_overlap_over_d = std::max(stats.max_overlap_over_d, ov);
  stats.contacts = nc;
  if (ov > cfg.max_overlap_over_d) {
    // name the grain with the largest overlap
    error = fmt::format("runaway overlap at grain id {}: {:.3g} d > {:.3g} d", worst, ov, cfg.max_overlap_over_d);
  }
  need_forces = false;
}

// One force evaluation on its own (before the first step, after plates or grains changed).
template <int D, bool PX, bool FR, bool BUD>
void Engine::Impl::forces() {
  if (row_contacts.size() != g.size()) row_contacts.assign(g.size(), 0);
  arm_blocks();
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num(), T = omp_get_num_threads();
    for_blocks(t, T, [&](int b) { pair_pass<D, PX, FR, BUD>(b, 0); });
#pragma omp barrier
    // no kick: the forces of the current positions only
    for_blocks(t, T, [&](int b) { grain_pass<D, PX, FR, BUD>(b, false, 0); });
  }
  finish_forces<BUD>(0);
}

// every variant (the step loop: integrator.cpp)
template void Engine::Impl::pair_pass<2, false, false, false>(int, int);
template void Engine::Impl::pair_pass<2, false, false, true>(int, int);
template void Engine::Impl::pair_pass<2, false, true, false>(int, int);
template void Engine::Impl::pair_pass<2, false, true, true>(int, int);
template void Engine::Impl::pair_pass<2, true, false, false>(int, int);
template void Engine::Impl::pair_pass<2, true, false, true>(int, int);
template void Engine::Impl::pair_pass<2, true, true, false>(int, int);
template void Engine::Impl::pair_pass<2, true, true, true>(int, int);
template void Engine::Impl::pair_pass<3, false, false, false>(int, int);
template void Engine::Impl::pair_pass<3, false, false, true>(int, int);
template void Engine::Impl::pair_pass<3, false, true, false>(int, int);
template void Engine::Impl::pair_pass<3, false, true, true>(int, int);
template void Engine::Impl::pair_pass<3, true, false, false>(int, int);
template void Engine::Impl::pair_pass<3, true, false, true>(int, int);
template void Engine::Impl::pair_pass<3, true, true, false>(int, int);
template void Engine::Impl::pair_pass<3, true, true, true>(int, int);
template void Engine::Impl::grain_pass<2, false, false, false>(int, bool, int);
template void Engine::Impl::grain_pass<2, false, false, true>(int, bool, int);
template void Engine::Impl::grain_pass<2, false, true, false>(int, bool, int);
template void Engine::Impl::grain_pass<2, false, true, true>(int, bool, int);
template void Engine::Impl::grain_pass<2, true, false, false>(int, bool, int);
template void Engine::Impl::grain_pass<2, true, false, true>(int, bool, int);
template void Engine::Impl::grain_pass<2, true, true, false>(int, bool, int);
template void Engine::Impl::grain_pass<2, true, true, true>(int, bool, int);
template void Engine::Impl::grain_pass<3, false, false, false>(int, bool, int);
template void Engine::Impl::grain_pass<3, false, false, true>(int, bool, int);
template void Engine::Impl::grain_pass<3, false, true, false>(int, bool, int);
template void Engine::Impl::grain_pass<3, false, true, true>(int, bool, int);
template void Engine::Impl::grain_pass<3, true, false, false>(int, bool, int);
template void Engine::Impl::grain_pass<3, true, false, true>(int, bool, int);
template void Engine::Impl::grain_pass<3, true, true, false>(int, bool, int);
template void Engine::Impl::grain_pass<3, true, true, true>(int, bool, int);
template void Engine::Impl::forces<2, false, false, false>();
template void Engine::Impl::forces<2, false, false, true>();
template void Engine::Impl::forces<2, false, true, false>();
template void Engine::Impl::forces<2, false, true, true>();
template void Engine::Impl::forces<2, true, false, false>();
template void Engine::Impl::forces<2, true, false, true>();
template void Engine::Impl::forces<2, true, true, false>();
template void Engine::Impl::forces<2, true, true, true>();
template void Engine::Impl::forces<3, false, false, false>();
template void Engine::Impl::forces<3, false, false, true>();
template void Engine::Impl::forces<3, false, true, false>();
template void Engine::Impl::forces<3, false, true, true>();
template void Engine::Impl::forces<3, true, false, false>();
template void Engine::Impl::forces<3, true, false, true>();
template void Engine::Impl::forces<3, true, true, false>();
template void Engine::Impl::forces<3, true, true, true>();
template void Engine::Impl::finish_forces<false>(int);
template void Engine::Impl::finish_forces<true>(int);

}  // namespace granjump::dem
