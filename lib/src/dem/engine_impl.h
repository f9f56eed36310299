// dem/engine_impl: the engine's state (Engine::Impl) shared by its units (internal to lib/src/dem):
//   engine.cpp         public interface, energy guard, state check;
//   neighbour_list.cpp cell list, half Verlet list with contact history carried over, work blocks, re-ordering;
//   forces.cpp         pair pass (grain-grain contacts), grain pass (force sums, base and plates, gravity, kick);
//   integrator.cpp     velocity-Verlet drift, rebuild test, the step loop (run);
//   threading.h        the threading scheme (which block touches what), contact_law.h the contact law.
// Each template member is instantiated for every variant in the unit that defines it (with_flags lists them).
#pragma once

#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "granjump/dem/contact_law.h"
#include "granjump/dem/engine.h"
#include "threading.h"
#include "vec.h"

namespace granjump::dem {

using namespace kernel;  // V<D>, W<D>, GrainView<D>, the threading scheme's types

// f(std::bool_constant<b>...) for the run-time flags b...: a compile-time variant per combination.
template <bool... B, class F>
void with_flags(F&& f) {
  f(std::bool_constant<B>{}...);
}
template <bool... B, class F, class... R>
void with_flags(F&& f, bool b, R... rest) {
  if (b)
    with_flags<B..., true>(f, rest...);
  else
    with_flags<B..., false>(f, rest...);
}

// Energy blow-up guard: the kinetic energy may exceed the energy the grains can have got (released potential
// energy + kinetic energy at start or insertion, energy conservation with dissipative contacts) only by this
// factor, which covers the initial elastic energy and the work of moving plates.
constexpr double energy_blowup_factor = 10.0;

// The neighbour cell grid of a rebuild: ncx x ncy x ncz cells of csx x csy x cut [m] from (x0, 0, zmin).
struct CellGrid {
  int ncx = 1, ncy = 1, ncz = 1;
  double x0 = 0, zmin = 0, csx = 0, csy = 0, cut = 0;
  std::size_t cells() const { return static_cast<std::size_t>(ncx) * ncy * ncz; }
  // a coordinate's cell: clamped in double before the cast (a NaN goes to cell 0)
  static int bin(double v, int cells) {
    return v >= 0 ? static_cast<int>(std::min(v, static_cast<double>(cells - 1))) : 0;
  }
  template <int D>
  void cell_of(const GrainState& g, std::size_t k, int& ix, int& iy, int& iz) const {
    ix = bin((g.x[k] - x0) / csx, ncx);
    iz = bin((g.z[k] - zmin) / cut, ncz);
    iy = 0;
    if constexpr (D == 3) iy = bin(g.y[k] / csy, ncy);
  }
};

// The engine's per-grain state beyond GrainState, in the grains' order: every column is declared here and listed
// once in for_each, through which the engine resizes, appends, swap-removes and re-orders them all (with
// GrainState::for_each_column: grains_for_each). A new per-grain field is one line here and its name in for_each.
struct GrainColumns {
  std::vector<double> mass, inv_m, inv_I;          // sphere mass [kg], 1/m, 1/I (I = 0.4 m r^2), from the radius
  std::vector<double> fx, fy, fz, tx, ty, tz;      // force [N] and torque [N m] of the last force evaluation
  std::vector<double> dispx, dispy, dispz;         // displacement since the last neighbour-list rebuild [m]
  std::vector<double> imgx;                        // periodic images crossed along x (potential energy in --check)
  std::vector<double> bhx, bhy, bhz;               // base contact's tangential history [m] (2-D uses x, z)
  std::vector<std::vector<double>> phx, phy, phz;  // each plate's tangential history [m]: ph?[plate][grain]
  template <class F>
  void for_each(F&& f) {
    for (auto* v :
         {&mass, &inv_m, &inv_I, &fx, &fy, &fz, &tx, &ty, &tz, &dispx, &dispy, &dispz, &imgx, &bhx, &bhy, &bhz})
      f(*v);
    for (auto* pv : {&phx, &phy, &phz})
      for (auto& v : *pv) f(v);
  }
};

class Engine::Impl : public GrainColumns {
 public:
  EngineConfig cfg;
  GrainState g;
  ContactLaw law;  // the contact law (dem/contact_law.h) of cfg.grains
  double gx = 0, gz = 0;
  int threads = 1;
  // Work blocks (see run()): block b owns the rows and grains [blk[b], blk[b+1]). One thread: one block, the
  // whole list. 2+ threads: nblk blocks (by the grain count), handed to whichever thread is free.
  int nblk = 1;
  bool multi = false;  // threads > 1
  // forces: per block, per component (fx, fy, fz, tx, ty, tz), size N each
  std::vector<std::vector<double>> buf[max_blocks];
  // half Verlet list (CSR)
  std::vector<std::size_t> row_start;
  std::vector<int> nbr;
  std::vector<double> hx, hy, hz;  // tangential history per pair entry
  std::vector<std::size_t> blk;    // block b: rows and grains [blk[b], blk[b+1])
  // next_block[q][t]: the next block of thread t's share in the current phase of counter set q (0: pair passes
  // and drifts, 1: the step loop's grain passes, which may begin while another thread still takes pair blocks);
  // one cache line each, taken with fetch_add by t and, once their own share is done, by the other threads; above
  // every share between regions (arm_blocks)
  NextBlock next_block[2][max_threads];
  void arm_blocks() {
    for (auto& q : next_block)
      for (auto& nb : q) nb.v.store(1 << 30, std::memory_order_relaxed);
  }
  SpinBarrier step_barrier;  // the step loop's barriers (run())
  // Step loop, 2+ threads on as many cores: no barrier between the pair and the grain pass. pair_done[b] = the
  // stamp of the last pair pass of block b (stored when it is complete); block b's grain pass waits until every
  // block of dep_mask[b] (b and the blocks whose rows add to b's grains, i.e. read their positions) has this
  // step's stamp, so its sums are complete and its drift moves no grain another block's pair pass still reads.
  Stamp pair_done[max_blocks];
  std::uint32_t dep_mask[max_blocks] = {};
  long pair_stamp = 0;  // the last stamp handed out
  void wait_pairs(int b, long stamp) const {
    for (std::uint32_t m = dep_mask[b]; m != 0; m &= m - 1) {
      const auto& f = pair_done[__builtin_ctz(m)].v;
      for (int k = 0; f.load(std::memory_order_acquire) < stamp; ++k) spin_pause(k);
    }
  }
  std::vector<Plate> plates;
  // cell list
  std::vector<int> cell_head, cell_next;
  // rebuild scratch, kept between rebuilds so their memory is reused (no page faults per rebuild): cells of the
  // grains, the previous list with its history (swapped with the live one), the per-thread candidate rows
  std::vector<int> cell_x, cell_y, cell_z;
  std::vector<std::size_t> old_start;
  std::vector<int> old_nbr;
  std::vector<double> old_hx, old_hy, old_hz;
  std::vector<std::vector<int>> rows_tmp;
  bool need_rebuild = true, need_forces = true;
  std::vector<long> old_of;  // new index -> old index (after removal/insertion), empty: identity
  double time = 0;
  EngineStats stats;
  bool budget_on = false;
  bool record_on = false;  // record the contacts of the force passes (step_recording_contacts), without the budget
  Budget bud;
  // Per-block partial results of one step, combined in block order (so a run depends only on the seed and the
  // block count), each on its own cache lines (no false sharing between the threads).
  struct alignas(64) Part {
    double max_ov = 0, diss = 0;    // largest overlap [m]; dashpot + slip work [J] (budget)
    std::int64_t worst_id = -1;     // grain of the largest overlap
    std::size_t contacts = 0;       // grain-grain contacts
    double sum[3] = {};             // drift: sums of the displacements since the last rebuild [m]
    double v2 = 0;                  // drift: largest v^2 [m^2/s^2]
    double dev = 0;                 // drift: largest squared deviation from the mean displacement [m^2]
    double lo[3] = {}, hi[3] = {};  // drift (2+ threads): bounding box of the displacements since the rebuild [m]
    bool bad = false;               // drift: a z outside [-d, z_lost], a NaN or inf
  };
  // part[p][b]: block b's drift results (and the 1-thread deviation) of the drifts with parity p; fpart[p][b]: its
  // force-pass results of the steps with parity p (2+ threads fuse the grain pass with the next drift, and a grain
  // pass may begin before the last barrier's slowest thread has read the last results: two sets each).
  Part part[2][max_blocks];
  Part fpart[2][max_blocks];
  std::vector<ContactRecord> records[max_blocks];  // the instrumented variant's contacts of each block's passes
  // A contact's record: ids, |F_n|, |F_t|, mu, the force f on i [N] and the branch vector b [m] (ContactRecord).
  template <int D>
  static ContactRecord contact_record(std::int64_t i, std::int64_t j, double fn, double ft, double mu, V<D> f, V<D> b) {
    ContactRecord r{i, j, fn, ft, mu};
    r.f[0] = f.x, r.f[2] = f.z, r.b[0] = b.x, r.b[2] = b.z;
    if constexpr (D == 3) r.f[1] = f.y, r.b[1] = b.y;
    return r;
  }
  std::vector<int> row_contacts;  // contacts per neighbour-list row at the last force pass (work split)
  // Block b's rows can add to grains of chunk c (grains [8c, 8c + 8), one cache line of a force buffer):
  // c in block_chunks[b] and b in chunk_blocks of c (CSR, blocks in increasing order). A block zeroes, and the
  // grain pass sums, only those chunks of its buffers, so no cache line of a buffer moves between the cores
  // without need. One block: every chunk.
  static constexpr int chunk_shift = 3;
  std::vector<std::size_t> bc_start, cb_start;
  std::vector<std::uint32_t> block_chunks, chunk_blocks;
  void mark_touched();
  // The threading scheme's sets (threading.h), for its debug assertions: chunk c is in block b's chunk set;
  // every block adding to b's grains is in dep_mask[b].
  bool block_touches(int b, std::size_t c) const {
    return std::binary_search(block_chunks.begin() + static_cast<long>(bc_start[b]),
                              block_chunks.begin() + static_cast<long>(bc_start[b + 1]), static_cast<std::uint32_t>(c));
  }
  bool deps_cover(int b) const {
    if (blk[b] == blk[b + 1]) return true;
    for (std::size_t c = blk[b] >> chunk_shift; c <= (blk[b + 1] - 1) >> chunk_shift; ++c)
      for (std::size_t k = cb_start[c]; k < cb_start[c + 1]; ++k)
        if (!(dep_mask[b] >> chunk_blocks[k] & 1u)) return false;
    return true;
  }
  // 2+ threads, at a rebuild: sort the grains by key (a cell index, x-major: neighbours get near indices, so a
  // work block's rows touch few other blocks' grains and each thread's blocks stay a compact region) with a
  // stable counting sort, and permute every per-grain array; old_of then maps to the indices of the last list
  // (tangential history and the work split carry over).
  void reorder(const std::vector<std::size_t>& key, std::size_t nkey);
  // f(column) for every per-grain column: the grain state's (GrainState::for_each_column) and the engine's.
  template <class F>
  void grains_for_each(F&& f) {
    g.for_each_column(f);
    for_each(f);
  }
  // Run f(b) for the blocks of one phase that thread t of T takes: first its own share of the blocks
  // [nblk t / T, nblk (t + 1) / T) in order (the same blocks every step: their data stays in t's cache), then
  // what is left of the other threads' shares (dynamic balancing). Each block is done exactly once. q: the
  // counter set; rot: a share from its second block, its first last (the grain pass: the first block's
  // neighbour in the share before, whose pair pass that thread does last, is then long done).
  template <class F>
  void for_blocks(int t, int T, F&& f, int q = 0, bool rot = false);
  long error_step = -1;
  std::string error;
  // Energy blow-up guard (check_state): energy_cap = KE + rotational + potential energy [J] of the grains at
  // construction, plus that of every grain inserted, minus that of every grain removed. Without energy input
  // (contacts only dissipate) KE + rotational energy <= energy_cap - PE(t) + the initial elastic energy.
  bool energy_ready = false;  // energy_cap is set at the first step (after the first neighbour list)
  double energy_cap = 0;
  double energy_avail_last = 0;  // (energy_cap - PE)_+ + M g d at the last check [J], for the per-step bound
  double mass_total = 0, mass_min = 0;

  double inertia(std::size_t i) const {  // I = 0.4 m r^2 [kg m^2] (also of a kinematic grain, whose inv_I is 0)
    return inv_I[i] > 0 ? 1.0 / inv_I[i] : 0.4 * mass[i] * g.r[i] * g.r[i];
  }
  void set_inertia(std::size_t i) {  // mass, inv_m, inv_I of grain i from its radius
    const double r = g.r[i];
    mass[i] = cfg.grains.rho_p * 4.0 / 3.0 * pi * r * r * r;  // sphere mass [kg]
    inv_m[i] = 1.0 / mass[i];
    inv_I[i] = 1.0 / (0.4 * mass[i] * r * r);  // sphere inertia 0.4 m r^2
  }
  // Every column of the engine sized to the grains (zeros for new entries), mass and inertia from the radii.
  void derive() {
    const std::size_t n = g.size();
    for_each([n](std::vector<double>& v) { v.resize(n, 0.0); });
    for (std::size_t i = 0; i < n; ++i) set_inertia(i);
    buf[0].resize(6);
    for (auto& b : buf[0]) b.assign(n, 0.0);
  }

  double wrap(double v, double L) const {
    if (v >= L) return v - L * std::floor(v / L);
    if (v < 0) return v - L * std::floor(v / L);
    return v;
  }

  // (with `reorder_grains` and 2+ threads: re-order the grains first; the step loop asks for it at the rebuilds
  // it triggers itself, not at those forced by grains added or removed, which the standing jump asks for every
  // few tens of steps)
  template <int D, bool PX, bool FR>
  void rebuild(bool reorder_grains = false);
  template <int D, bool PX>
  CellGrid wrap_and_grid();  // (pieces of rebuild)
  template <int D, bool PX, bool FR>
  void candidate_rows(const CellGrid& grid);
  void split_blocks();
  template <int D, bool PX, bool FR, bool BUD>
  void forces();
  // The pieces of a step, run by every thread t of a parallel region (a barrier between consecutive pieces):
  // (each of block b: its rows, its grains)
  // (force results into fpart[par][b])
  template <int D, bool PX, bool FR, bool BUD>
  void pair_pass(int b, int par);  // grain-grain contacts of b's rows
  template <int D, bool PX, bool FR, bool BUD>
  void grain_pass(int b, bool kick, int par);  // sums, walls, gravity, kick
  // first half kick, drift, guard data, displacement sums (and with BOX their bounding box)
  template <int D, bool PX, bool BOX>
  void drift_pass(int b, int dp);
  template <int D>
  void deviation_pass(int dp);  // 1 thread: largest deviation from the mean displacement
  template <bool BUD>
  void finish_forces(int par);                                // combine the force passes' partial results (one thread)
  bool overlap_exceeded(int par) const;                       // the largest overlap of the last force pass > the limit
  enum class Leave { done, rebuild, guard, overlap, check };  // why run() left a parallel region
  template <int D, bool PX, bool FR, bool BUD>
  void run(long n);
  template <int D, bool PX, class Sync>
  void drift_and_test(int t, int T, int dp, bool drift_done, Sync&& sync, double& w, double& vv, bool& b);
  template <int D, bool PX, bool FR>
  void serial_work(Leave leave, double worst, double v2, bool bad);
  void check_state(long step_index);
  double grain_energy(std::size_t i) const;       // 1/2 m v^2 + 1/2 I w^2 + potential_energy(i) of grain i [J]
  double potential_energy(std::size_t i) const {  // -m g.r in the chute frame, x unwrapped [J]
    return -mass[i] * (gx * (g.x[i] + imgx[i] * cfg.length_x_m) + gz * g.z[i]);
  }
  double energy_floor() const { return mass_total * std::abs(cfg.gravity_m_s2) * cfg.grains.d_m; }  // M g d [J]
  void init_energy();
  double elastic_energy() const;  // normal + tangential springs of grain-grain and base contacts [J]
  [[noreturn]] void throw_energy(long step_index, double ke_j, double bound_j, std::size_t fastest, const char* what);
};

template <class F>
void Engine::Impl::for_blocks(int t, int T, F&& f, int q, bool rot) {
  if (!multi) {
    if (t == 0) f(0);
    return;
  }
  const int B = nblk;
  NextBlock* next = next_block[q];
  // Thread t resets its own counter at the start of the phase; a thread that takes from it before that sees the
  // value left by the last phase of set q (past the end of the share: nothing to take), so every block is done
  // once.
  next[t].v.store(B * t / T, std::memory_order_relaxed);
  for (int k = 0; k < T; ++k) {  // own share first, then help the others
    const int u = (t + k) % T, beg = B * u / T, end = B * (u + 1) / T;
    for (;;) {
      int b = next[u].v.fetch_add(1, std::memory_order_relaxed);
      if (b >= end) break;
      if (rot && ++b == end) b = beg;
      f(b);
    }
  }
}

}  // namespace granjump::dem
